//! Marching squares: the contour lines of a field sampled on a grid.

/// One straight piece of a contour line, from one point `(x, y)` to another.
pub type Segment = [(f64, f64); 2];

/// The contour segments at `level` of the field `z` sampled at the grid
/// points `(xs[i], ys[j])`, with `z[j * xs.len() + i]`.
///
/// Each grid square whose four corners are finite contributes zero, one or
/// two segments whose ends lie on the square's edges, placed by linear
/// interpolation (exact for a field linear along the edges). A corner equal
/// to the level counts as above it. The two ambiguous (saddle) cases are
/// resolved by the mean of the four corners. Squares with a NaN corner
/// (an empty histogram bin) are skipped. Returns nothing if `z` does not
/// have `xs.len() * ys.len()` values.
#[must_use]
pub fn marching_squares(xs: &[f64], ys: &[f64], z: &[f64], level: f64) -> Vec<Segment> {
    let (nx, ny) = (xs.len(), ys.len());
    let mut out = Vec::new();
    if nx < 2 || ny < 2 || z.len() != nx * ny {
        return out;
    }
    for j in 0..ny - 1 {
        for i in 0..nx - 1 {
            // Corners counter-clockwise from bottom-left.
            let p = [
                (xs[i], ys[j]),
                (xs[i + 1], ys[j]),
                (xs[i + 1], ys[j + 1]),
                (xs[i], ys[j + 1]),
            ];
            let v = [
                z[j * nx + i],
                z[j * nx + i + 1],
                z[(j + 1) * nx + i + 1],
                z[(j + 1) * nx + i],
            ];
            if v.iter().any(|x| !x.is_finite()) {
                continue;
            }
            let above: [bool; 4] = v.map(|x| x >= level);
            let case = above
                .iter()
                .enumerate()
                .fold(0u8, |c, (k, &a)| c | (u8::from(a) << k));
            // The crossing point on edge e (from corner e to corner e + 1).
            let cross = |e: usize| -> (f64, f64) {
                let (a, b) = (e, (e + 1) % 4);
                let t = (level - v[a]) / (v[b] - v[a]);
                let t = if t.is_finite() {
                    t.clamp(0.0, 1.0)
                } else {
                    0.5
                };
                (
                    p[a].0 + t * (p[b].0 - p[a].0),
                    p[a].1 + t * (p[b].1 - p[a].1),
                )
            };
            // Edges crossed: e0 bottom (0-1), e1 right (1-2), e2 top (2-3),
            // e3 left (3-0).
            let pairs: &[(usize, usize)] = match case {
                0 | 15 => &[],
                1 | 14 => &[(3, 0)],
                2 | 13 => &[(0, 1)],
                3 | 12 => &[(3, 1)],
                4 | 11 => &[(1, 2)],
                6 | 9 => &[(0, 2)],
                7 | 8 => &[(2, 3)],
                5 | 10 => {
                    let centre_above = (v.iter().sum::<f64>() / 4.0) >= level;
                    // Case 5: corners 0 and 2 above. If the centre is above,
                    // the above region connects 0 and 2 and the lines cut
                    // off corners 1 and 3.
                    match (case == 5, centre_above) {
                        (true, true) | (false, false) => &[(0, 1), (2, 3)],
                        _ => &[(3, 0), (1, 2)],
                    }
                }
                _ => &[],
            };
            for &(a, b) in pairs {
                out.push([cross(a), cross(b)]);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn saddle_is_split_by_the_centre_value() {
        let xs = [0.0, 1.0];
        let ys = [0.0, 1.0];
        // Bottom-left and top-right high, the other two low; mean 0.5.
        let z = [1.0, 0.0, 0.0, 1.0];
        // Centre above 0.4: the high corners connect, the lines cut off the
        // low corners (1, 0) and (0, 1).
        let low = marching_squares(&xs, &ys, &z, 0.4);
        assert_eq!(low.len(), 2);
        assert!(
            low.iter()
                .any(|s| s.contains(&(0.6, 0.0)) && s.contains(&(1.0, 0.4)))
        );
        // Centre below 0.6: the lines cut off the high corners instead.
        let high = marching_squares(&xs, &ys, &z, 0.6);
        assert_eq!(high.len(), 2);
        let near =
            |p: (f64, f64), q: (f64, f64)| (p.0 - q.0).abs() < 1e-12 && (p.1 - q.1).abs() < 1e-12;
        let cuts = |s: &Segment, a, b| {
            (near(s[0], a) && near(s[1], b)) || (near(s[0], b) && near(s[1], a))
        };
        assert!(
            high.iter().any(|s| cuts(s, (0.0, 0.4), (0.4, 0.0))),
            "{high:?}"
        );
        assert!(marching_squares(&xs, &ys, &z, 2.0).is_empty());
    }
}
