//! No panic may cross the FFI boundary: every Python entry point in
//! `src/python/` runs its work inside `errors::catch_panic` (directly or via
//! `compute`, which releases the GIL and calls it, or `guard`, which runs a
//! whole body with the GIL held), so a residual panic
//! becomes `iavoid.InternalError` with context. `catch_panic` itself is tested
//! in `iavoid::error`; this test checks, by reading the binding's source, that
//! every `#[pyfunction]` and every method of a `#[pymethods]` block uses it.
//! A method that provably cannot panic may opt out with a `// no-panic: why`
//! comment in its body.

use std::path::Path;

/// The first `fn` at or after `from`: its name and the byte range of its
/// brace-matched body.
fn next_fn(src: &str, from: usize) -> Option<(String, usize, usize)> {
    let at = from + src[from..].find("fn ")?;
    let name: String = src[at + 3..]
        .chars()
        .take_while(|c| c.is_alphanumeric() || *c == '_')
        .collect();
    let open = at + src[at..].find('{')?;
    let close = matching_brace(src, open)?;
    Some((name, open, close + 1))
}

/// The index of the `}` closing the `{` at `open`.
fn matching_brace(src: &str, open: usize) -> Option<usize> {
    let mut depth = 0usize;
    for (i, c) in src[open..].char_indices() {
        match c {
            '{' => depth += 1,
            '}' => {
                depth -= 1;
                if depth == 0 {
                    return Some(open + i);
                }
            }
            _ => {}
        }
    }
    None
}

fn guarded(body: &str) -> bool {
    body.contains("compute(")
        || body.contains("catch_panic(")
        || body.contains("detach_watched(")
        || body.contains("guard(")
        || body.contains("// no-panic:")
}

#[test]
fn every_python_entry_point_catches_panics() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/python");
    let mut checked = Vec::new();
    let mut unguarded = Vec::new();
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .expect("src/python")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "rs"))
        .collect();
    files.sort();
    for file in files {
        let src = std::fs::read_to_string(&file).unwrap();
        let fname = file.file_name().unwrap().to_string_lossy().to_string();
        let mut check = |name: String, body: &str| {
            checked.push(format!("{fname}::{name}"));
            if !guarded(body) {
                unguarded.push(format!("{fname}::{name}"));
            }
        };
        for (at, _) in src.match_indices("#[pyfunction]") {
            let (name, a, b) = next_fn(&src, at).expect("a function after #[pyfunction]");
            check(name, &src[a..b]);
        }
        for (at, _) in src.match_indices("#[pymethods]") {
            // Each fn inside the impl block.
            let open = at + src[at..].find('{').expect("impl block");
            let close = matching_brace(&src, open).expect("end of impl block");
            let mut pos = open + 1;
            while let Some((name, a, b)) = next_fn(&src[..close], pos) {
                check(name, &src[a..b]);
                pos = b;
            }
        }
    }
    assert!(
        checked.len() >= 4,
        "expected the solver entry points, found {checked:?}"
    );
    println!("checked: {checked:?}");
    assert!(
        unguarded.is_empty(),
        "entry points without catch_panic: {unguarded:?}"
    );
}
