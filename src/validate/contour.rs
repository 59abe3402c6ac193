//! Contour lines of a field known at the centres of a grid's cells, by
//! marching squares (Lorensen & Cline's 2-D case): each 2 × 2 block of
//! centres is cut where linear interpolation along its edges crosses the
//! level; a saddle is resolved by the block's mean. A block with a cell that
//! did not run is left out, so no contour is drawn through a missing cell.
//! Written here rather than taken from the `contour` crate, which needs the
//! whole grid and would add `geo-types` for sixty lines.

/// A point in cell coordinates: cell (row r, column c) spans [c, c + 1] ×
/// [r, r + 1], its centre at (c + ½, r + ½).
pub type Point = (f64, f64);

/// The boundary of a field of categories: the cell edges between
/// neighbouring cells that both ran and `differ`.
pub fn edges<T>(cells: &[Vec<Option<T>>], differ: impl Fn(&T, &T) -> bool) -> Vec<(Point, Point)> {
    let at = |r: usize, c: usize| cells.get(r)?.get(c)?.as_ref();
    let mut out = Vec::new();
    for (r, row) in cells.iter().enumerate() {
        for c in 0..row.len() {
            let Some(here) = at(r, c) else { continue };
            let (x, y) = (c as f64, r as f64);
            // The edge to the next column's cell, then to the next row's.
            let neighbours = [
                (at(r, c + 1), ((x + 1.0, y), (x + 1.0, y + 1.0))),
                (at(r + 1, c), ((x, y + 1.0), (x + 1.0, y + 1.0))),
            ];
            for (there, edge) in neighbours {
                if there.is_some_and(|t| differ(here, t)) {
                    out.push(edge);
                }
            }
        }
    }
    out
}

/// The segments of the contour at `level` of `cells[row][column]`. A grid
/// one cell wide (or high) has no blocks: there the contour is where the
/// level falls between two neighbouring centres, drawn across the cells.
pub fn segments(cells: &[Vec<Option<f64>>], level: f64) -> Vec<(Point, Point)> {
    if cells.iter().all(|row| row.len() == 1) {
        let column: Vec<Option<f64>> = cells.iter().map(|row| row[0]).collect();
        return crossings(&column, level)
            .into_iter()
            .map(|y| ((0.0, y), (1.0, y)))
            .collect();
    }
    if cells.len() == 1 {
        return crossings(&cells[0], level)
            .into_iter()
            .map(|x| ((x, 0.0), (x, 1.0)))
            .collect();
    }
    let mut out = Vec::new();
    for r in 0..cells.len().saturating_sub(1) {
        for c in 0..cells[r].len().saturating_sub(1) {
            let at = |dr: usize, dc: usize| cells.get(r + dr)?.get(c + dc).copied().flatten();
            // Corners in turn: (r, c), (r, c+1), (r+1, c+1), (r+1, c).
            let corners = [at(0, 0), at(0, 1), at(1, 1), at(1, 0)];
            let Some(v) = corners.into_iter().collect::<Option<Vec<f64>>>() else {
                continue;
            };
            let centre = |k: usize| {
                let (dr, dc) = [(0, 0), (0, 1), (1, 1), (1, 0)][k];
                ((c + dc) as f64 + 0.5, (r + dr) as f64 + 0.5)
            };
            block(&v, level, centre, &mut out);
        }
    }
    out
}

/// Where along a line of cells (centres at k + ½) the level falls between
/// two neighbours that both ran.
fn crossings(line: &[Option<f64>], level: f64) -> Vec<f64> {
    line.windows(2)
        .enumerate()
        .filter_map(|(k, w)| {
            let (a, b) = (w[0]?, w[1]?);
            ((a >= level) != (b >= level)).then(|| k as f64 + 0.5 + (level - a) / (b - a))
        })
        .collect()
}

/// One block's segments: `v` at its corners (in turn around it), `at(k)`
/// the position of corner k.
fn block(v: &[f64], level: f64, at: impl Fn(usize) -> Point, out: &mut Vec<(Point, Point)>) {
    let high = |k: usize| v[k] >= level;
    // Edge k runs from corner k to corner k + 1; where it crosses the level.
    let crossing = |k: usize| -> Option<Point> {
        let (a, b) = (k, (k + 1) % 4);
        if high(a) == high(b) {
            return None;
        }
        let t = (level - v[a]) / (v[b] - v[a]);
        let (pa, pb) = (at(a), at(b));
        Some((pa.0 + t * (pb.0 - pa.0), pa.1 + t * (pb.1 - pa.1)))
    };
    let cut: Vec<(usize, Point)> = (0..4).filter_map(|k| crossing(k).map(|p| (k, p))).collect();
    match cut.len() {
        2 => out.push((cut[0].1, cut[1].1)),
        4 => {
            // A saddle: isolate each corner on the other side from the block's mean.
            let mean_high = v.iter().sum::<f64>() / 4.0 >= level;
            let edge = |k: usize| cut[k].1;
            for corner in (0..4).filter(|&k| high(k) != mean_high) {
                // Corner k lies between edge k − 1 and edge k.
                out.push((edge((corner + 3) % 4), edge(corner)));
            }
        }
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_categorical_boundary_runs_along_the_cell_edges_between_unlike_neighbours() {
        // 2 × 2, the top-right cell unlike the others, the bottom-left missing.
        let cells = vec![vec![None, Some(0)], vec![Some(0), Some(1)]];
        let mut e = super::edges(&cells, |a, b| a != b);
        e.sort_by(|a, b| a.partial_cmp(b).unwrap());
        assert_eq!(e, vec![((1.0, 1.0), (1.0, 2.0)), ((1.0, 1.0), (2.0, 1.0))]);
    }

    use super::*;

    fn close(a: Point, b: Point) -> bool {
        (a.0 - b.0).abs() < 1e-12 && (a.1 - b.1).abs() < 1e-12
    }

    #[test]
    fn a_field_rising_along_the_columns_has_a_straight_contour_where_it_crosses() {
        // Centres at x = 0.5, 1.5, 2.5, 3.5 hold 0, 1/3, 2/3, 1: the level 0.5
        // lies halfway between the second and the third, at x = 2, on every row.
        let row = vec![Some(0.0), Some(1.0 / 3.0), Some(2.0 / 3.0), Some(1.0)];
        let cells = vec![row.clone(), row.clone(), row];
        let s = segments(&cells, 0.5);
        assert_eq!(s.len(), 2, "{s:?}");
        for (a, b) in &s {
            assert!(
                (a.0 - 2.0).abs() < 1e-12 && (b.0 - 2.0).abs() < 1e-12,
                "{s:?}"
            );
            assert!(((a.1 - b.1).abs() - 1.0).abs() < 1e-12, "{s:?}");
        }
        assert!(segments(&cells, 2.0).is_empty(), "a level above the field");
    }

    #[test]
    fn a_grid_one_cell_wide_is_cut_across_where_the_level_falls() {
        // Centres at y = 0.5, 1.5, 2.5 hold 0.04, 0.08, 0.16: 0.10 lies a
        // quarter of the way from the second to the third, at y = 1.75.
        let cells = vec![vec![Some(0.04)], vec![Some(0.08)], vec![Some(0.16)]];
        let s = segments(&cells, 0.10);
        assert_eq!(s.len(), 1, "{s:?}");
        assert!(
            close(s[0].0, (0.0, 1.75)) && close(s[0].1, (1.0, 1.75)),
            "{s:?}"
        );
        let row = vec![cells.iter().map(|r| r[0]).collect::<Vec<_>>()];
        let s = segments(&row, 0.10);
        assert!(
            close(s[0].0, (1.75, 0.0)) && close(s[0].1, (1.75, 1.0)),
            "{s:?}"
        );
    }

    #[test]
    fn a_missing_cell_leaves_its_blocks_out() {
        let cells = vec![
            vec![Some(0.0), Some(1.0), Some(1.0)],
            vec![Some(0.0), None, Some(1.0)],
        ];
        // Both blocks touch the missing cell: no contour.
        assert!(segments(&cells, 0.5).is_empty());
    }

    #[test]
    fn a_saddle_isolates_the_corners_on_the_other_side_of_the_mean() {
        // High corners on one diagonal, mean 0.55 ≥ 0.5: the two low corners
        // are cut off, each by a segment from the middle of one edge to the
        // middle of the next.
        let cells = vec![vec![Some(1.0), Some(0.0)], vec![Some(0.2), Some(1.0)]];
        let s = segments(&cells, 0.5);
        assert_eq!(s.len(), 2, "{s:?}");
        // Corner (r 0, c 1) at (1.5, 0.5) is low: cut between the bottom edge
        // (x = 1, y = 0.5) and the right edge (x = 1.5, y = 1).
        assert!(s
            .iter()
            .any(|&(a, b)| close(a, (1.0, 0.5)) && close(b, (1.5, 1.0))));
    }
}
