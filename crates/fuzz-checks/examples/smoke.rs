// Throwaway: random byte strings through every check (not committed).
use iavoid_fuzz_checks::interval_checks::*;
use iavoid_fuzz_checks::solver_checks::*;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let which = args[1].as_str();
    if args.len() > 3 {
        let d = std::fs::read(&args[3]).unwrap();
        match which {
            "vs" => check_solver(Target::Vs, &d),
            "ia" => check_solver(Target::Ia, &d),
            "orca2" => check_solver(Target::Orca2, &d),
            "orca2o" => check_solver(Target::Orca2Obstacles, &d),
            "orca3" => check_solver(Target::Orca3, &d),
            _ => panic!(),
        };
        return;
    }
    let n: usize = args[2].parse().unwrap();
    let mut s: u64 = 0x9E3779B97F4A7C15;
    let mut next = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        s
    };
    std::panic::set_hook(Box::new(|_| {}));
    let mut fails = 0;
    let mut classes = std::collections::BTreeMap::new();
    let mut sigs = std::collections::BTreeMap::new();
    for it in 0..n {
        let len = (next() % 400) as usize;
        let data: Vec<u8> = (0..len).map(|_| next() as u8).collect();
        let f = |d: &[u8]| match which {
            "arith" => check_arith(d),
            "elem" => check_elementary(d),
            "vector" => check_vector(d),
            "vo2" => check_solver(Target::Vo2, d),
            "vo3" => check_solver(Target::Vo3, d),
            "orca2" => check_solver(Target::Orca2, d),
            "orca2o" => check_solver(Target::Orca2Obstacles, d),
            "orca3" => check_solver(Target::Orca3, d),
            "vs" => check_solver(Target::Vs, d),
            "ia" => check_solver(Target::Ia, d),
            _ => panic!(),
        };
        if std::env::var("TRACE").is_ok() {
            std::fs::write(format!("/tmp/cur_{which}"), &data).unwrap();
        }
        let t0 = std::time::Instant::now();
        let r = std::panic::catch_unwind(|| f(&data));
        let dt = t0.elapsed().as_secs_f64();
        if dt > 0.5 {
            println!("iter {it}: slow {dt:.2}s");
            std::fs::write(format!("/tmp/slow_{which}_{it}"), &data).unwrap();
        }
        if let Err(e) = r {
            fails += 1;
            let msg = e
                .downcast_ref::<String>()
                .cloned()
                .or(e.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            let class = data.first().map_or(0, |b| b % 3);
            *classes.entry(class).or_insert(0usize) += 1;
            let sig: String = msg
                .lines()
                .next()
                .unwrap_or("")
                .rsplit("): ")
                .next()
                .unwrap_or("")
                .chars()
                .filter(|c| !c.is_ascii_digit())
                .take(70)
                .collect();
            let key = format!("c{class} {sig}");
            let first = !sigs.contains_key(&key);
            *sigs.entry(key).or_insert(0usize) += 1;
            if first {
                println!("iter {it} class {class}: {}", &msg[..msg.len().min(600)]);
                std::fs::write(format!("/tmp/smoke_{which}_{fails}_c{class}"), &data).unwrap();
                println!("   -> /tmp/smoke_{which}_{fails}_c{class}");
            }
        }
    }
    for (k, v) in &sigs {
        println!("  {v:6} {k}");
    }
    println!("{which}: {fails} failures of {n}; by class {classes:?}");
}
