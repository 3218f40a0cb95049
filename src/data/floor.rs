//! Floor-plan geometry the generator and the statistics share (ATISS measures positions from
//! the floor-plan centroid; the generator hangs lamps over it).

/// Area-weighted centroid of an `[x, z]` polygon (the vertex mean for a degenerate one).
pub fn floor_centroid(poly: &[[f32; 2]]) -> [f32; 2] {
    let n = poly.len();
    let (mut a, mut cx, mut cz) = (0.0f64, 0.0f64, 0.0f64);
    for i in 0..n {
        let (p, q) = (poly[i], poly[(i + 1) % n]);
        let c = p[0] as f64 * q[1] as f64 - q[0] as f64 * p[1] as f64;
        a += c;
        cx += (p[0] as f64 + q[0] as f64) * c;
        cz += (p[1] as f64 + q[1] as f64) * c;
    }
    if a.abs() < 1e-12 {
        let m = poly.iter().fold([0.0f32; 2], |s, p| [s[0] + p[0], s[1] + p[1]]);
        return [m[0] / n.max(1) as f32, m[1] / n.max(1) as f32];
    }
    [(cx / (3.0 * a)) as f32, (cz / (3.0 * a)) as f32]
}
