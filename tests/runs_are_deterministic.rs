//! A CPU run gives bit-identical results on every repetition and for any thread count.

mod common;

fn run(threads: usize) -> (Vec<[u64; 2]>, Vec<u64>) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let solver = common::cavity_after(30, &["resolution.particles=31"]);
        let p = &solver.particles;
        (
            p.position
                .iter()
                .map(|x| [x.x.to_bits(), x.y.to_bits()])
                .collect(),
            p.pressure.iter().map(|x| x.to_bits()).collect(),
        )
    })
}

#[test]
fn same_bits_for_any_thread_count() {
    let one = run(1);
    assert_eq!(one, run(1), "two runs on one thread differ");
    assert_eq!(one, run(2), "one and two threads differ");
    assert_eq!(one, run(3), "one and three threads differ");
}
