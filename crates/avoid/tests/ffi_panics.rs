//! No panic may cross the FFI boundary: every Python entry point in
//! `src/python/` runs its work inside `errors::catch_panic` (directly or via
//! `compute`, which releases the GIL and calls it), so a residual panic
//! becomes `iavoid.InternalError` with context. `catch_panic` itself is tested
//! in `iavoid::error`; this test checks, by reading the binding's source, that
//! every `#[pyfunction]` and every method of a `#[pymethods]` block uses it.
//! A method that provably cannot panic may opt out with a `// no-panic: why`
//! comment in its body.

use std::path::Path;

/// The body of the first `fn` at or after `from` (brace-matched).
fn fn_body(src: &str, from: usize) -> Option<(String, &str)> {
    let at = from + src[from..].find("fn ")?;
    let name: String = src[at + 3..]
        .chars()
        .take_while(|c| c.is_alphanumeric() || *c == '_')
        .collect();
    let open = at + src[at..].find('{')?;
    let mut depth = 0usize;
    for (i, c) in src[open..].char_indices() {
        match c {
            '{' => depth += 1,
            '}' => {
                depth -= 1;
                if depth == 0 {
                    return Some((name, &src[open..open + i + 1]));
                }
            }
            _ => {}
        }
    }
    None
}

fn guarded(body: &str) -> bool {
    body.contains("compute(") || body.contains("catch_panic(") || body.contains("// no-panic:")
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
        for (at, _) in src.match_indices("#[pyfunction]") {
            let (name, body) = fn_body(&src, at).expect("a function after #[pyfunction]");
            checked.push(format!("{fname}::{name}"));
            if !guarded(body) {
                unguarded.push(format!("{fname}::{name}"));
            }
        }
        for (at, _) in src.match_indices("#[pymethods]") {
            // The impl block, then each fn in it.
            let open = at + src[at..].find('{').unwrap();
            let (_, block) = fn_body(&format!("fn impl_block {}", &src[open..]), 0)
                .map(|(n, b)| (n, b.to_string()))
                .unwrap();
            let mut pos = 0;
            while let Some((name, body)) = fn_body(&block, pos) {
                checked.push(format!("{fname}::{name}"));
                if !guarded(body) {
                    unguarded.push(format!("{fname}::{name}"));
                }
                pos = block.find(body).unwrap() + body.len();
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
