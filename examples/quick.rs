use zweibein::generate::*;
use zweibein::gravity::Method;
use zweibein::pipeline::*;
use zweibein::progress::Silent;
fn stats(name: &str, s: &Surface, method: Method) {
    let mut p = Pipeline::new(s.mesh.clone()).with_exact(s.exact_gaussian.clone());
    let out = p
        .run(
            Options {
                method,
                ..Default::default()
            },
            &Silent,
        )
        .unwrap();
    let ex = p
        .run(
            Options {
                method: Method::Exact,
                ..Default::default()
            },
            &Silent,
        )
        .unwrap();
    let c = &out.curvature;
    let (mut n, mut sr, mut se, mut sk) = (0, 0.0, 0.0, 0.0);
    for f in 0..c.faces.r.len() {
        if c.faces.undefined[f].is_none() {
            n += 1;
            sr += c.faces.r[f];
            se += (c.faces.r[f] - 2.0).powi(2);
            sk += (c.faces.k[f] - ex.curvature.faces.k[f]).powi(2);
        }
    }
    let sum = c.summary();
    println!("{name} {:?}: defined {n}, mean R {:.6}, RMS(R-2) {:.5}, RMS(K-Kex) {:.6}, total/2pi {:?}, maxres {:e}, undefined {:?} clashes {} frame {}",
      method, sr / n as f64, (se / n as f64).sqrt(), (sk / n as f64).sqrt(), sum.total_over_2pi, sum.max_residual, sum.undefined_faces, out.labelling.clashes.len(), out.labelling.frame_clashes);
}
fn main() {
    let s = cube_sphere(64);
    let t = torus(2.0, 1.0, 192, 96);
    let t2 = torus(2.0, 1.0, 96, 48);
    for m in [Method::Paper, Method::Holonomy, Method::AngleDefect] {
        stats("sphere64", &s, m);
        stats("torus192", &t, m);
        stats("torus96", &t2, m);
    }
}
