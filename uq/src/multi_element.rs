//! Multi-element collocation of a function that is smooth between boundaries where its
//! character changes (a kink or a jump where one regime hands over to another), in the
//! spirit of Wan and Karniadakis's multi-element gPC (2005), with the elements fitted to
//! the boundaries instead of refined towards them.
//!
//! The function is seen along *lines* of one input, the split input, in its probability
//! coordinate u = F(x) in (0, 1) (uniform: its conditional measure on an element is
//! uniform in u, whatever the input's family). At each point the function gives its value
//! (or none: undefined there) and a *label* of its character. Along a line:
//! 1. a scan of `scan` points finds neighbours with different labels;
//! 2. each such bracket is bisected on the label to `location_tolerance` in u (a third
//!    label inside a bracket is located too), giving the boundaries;
//! 3. each piece between boundaries is integrated by nested rules (Fejer's second rule,
//!    `legendre::fejer2`) of increasing order in its own interval until the piece's mean and mean square change by less
//!    than `tolerance` (relative) from one order to the next; the last change is the
//!    piece's error estimate (an estimate of the lower order's error, so conservative);
//! 4. a node of a piece whose label is not the piece's is a boundary the scan missed:
//!    it is located against its neighbour and the line is resolved again.
//!
//! With more inputs the other coordinates are the nodes of an outer rule (the caller's:
//! e.g. a tensor Gauss-Hermite rule in standard normal coordinates), one line per outer
//! node; since each piece's boundaries are located on every line, the pieces are curved
//! elements following the boundary surface, and the outer integrand (each line's
//! moments) stays smooth as long as the sequence of labels is the same on every line.

use crate::hermite::Rule1d;
use crate::legendre::{Barycentric, fejer2};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// What the function says at one point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// Its value (None: the quantity is undefined at this point).
    pub value: Option<f64>,
    /// Its character: points of one piece share it.
    pub label: String,
}

/// How lines are resolved.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct LineOptions {
    /// Points of the first scan, at (i + 1/2) / scan.
    pub scan: usize,
    /// Width in u below which a bracket counts as located.
    pub location_tolerance: f64,
    /// Node counts of Fejer's second rule tried on each piece, increasing, each 2n + 1
    /// of the one before (nested: a refinement keeps every value).
    pub orders: Vec<usize>,
    /// Relative change of a piece's mean and mean square between orders that ends it.
    pub tolerance: f64,
    /// Largest number of evaluations on one line.
    pub max_evaluations: usize,
}

impl Default for LineOptions {
    fn default() -> Self {
        Self {
            scan: 9,
            location_tolerance: 1e-8,
            orders: vec![3, 7, 15, 31, 63, 127],
            tolerance: 1e-6,
            max_evaluations: 2000,
        }
    }
}

/// A located boundary.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Boundary {
    /// Where (u), the middle of the final bracket.
    pub location: f64,
    /// Half the final bracket's width.
    pub uncertainty: f64,
    /// The label below it.
    pub below: String,
    /// The label above it.
    pub above: String,
    /// Why the bisection stopped before the tolerance, if it did: the function failed at
    /// a midpoint (e.g. at a degenerate point of a codimension-two boundary, where the
    /// analysis is ill-posed), so the bracket at that moment is the location.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limited: Option<String>,
}

/// One piece of a line: the interval between two boundaries (or the ends), its rule and
/// its values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Piece {
    /// Lower end (u).
    pub lower: f64,
    /// Upper end (u).
    pub upper: f64,
    /// The label.
    pub label: String,
    /// The nodes of the last rule (u).
    pub nodes: Vec<f64>,
    /// Their weights, summing to upper - lower (probabilities).
    pub weights: Vec<f64>,
    /// The values there (None: undefined).
    pub values: Vec<Option<f64>>,
    /// The conditional mean of the function on the piece (None where undefined).
    pub mean: Option<f64>,
    /// The conditional mean square.
    pub mean_square: Option<f64>,
    /// The change of the mean and of the mean square about the line's center from the
    /// previous order.
    pub error: [f64; 2],
    /// Whether the change fell below the tolerance.
    pub converged: bool,
}

/// A resolved line.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Line {
    /// The pieces, in order.
    pub pieces: Vec<Piece>,
    /// The boundaries between them.
    pub boundaries: Vec<Boundary>,
    /// Evaluations of the function.
    pub evaluations: usize,
    /// The scan's mean value: the pieces' second-moment errors are of (f - center)^2.
    pub center: f64,
}

/// Why a line could not be resolved.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LineError<E> {
    /// The function failed.
    #[error("{0}")]
    Function(E),
    /// The evaluation budget is spent.
    #[error("the line took more than {0} evaluations")]
    Budget(usize),
}

impl Line {
    /// The probability of the pieces where the function is defined.
    pub fn defined_probability(&self) -> f64 {
        self.pieces
            .iter()
            .filter(|p| p.mean.is_some())
            .map(|p| p.upper - p.lower)
            .sum()
    }

    /// E[f 1_defined] and E[f^2 1_defined] over the line, and the error estimates of
    /// the first and of E[(f - center)^2 1_defined] (the pieces' errors and, at each
    /// boundary, the jump of the one-sided values times the location's uncertainty).
    pub fn moments(&self) -> ([f64; 2], [f64; 2]) {
        let mut m = [0.0; 2];
        let mut e = [0.0; 2];
        for p in &self.pieces {
            if let (Some(a), Some(b)) = (p.mean, p.mean_square) {
                let w = p.upper - p.lower;
                m[0] += w * a;
                m[1] += w * b;
                e[0] += w * p.error[0];
                e[1] += w * p.error[1];
            }
        }
        for (k, b) in self.boundaries.iter().enumerate() {
            let side = |p: &Piece, at: f64| p.mean.map(|_| p.value_at(at));
            let (lo, hi) = (
                side(&self.pieces[k], b.location),
                side(&self.pieces[k + 1], b.location),
            );
            let (l, h) = (lo.unwrap_or(0.0), hi.unwrap_or(0.0));
            let c = self.center;
            e[0] += (h - l).abs() * b.uncertainty;
            e[1] += ((h - c).powi(2) - (l - c).powi(2)).abs() * b.uncertainty;
        }
        (m, e)
    }

    /// The value of the line's interpolant at u (None where undefined).
    pub fn value_at(&self, u: f64) -> Option<f64> {
        let p = self
            .pieces
            .iter()
            .find(|p| u <= p.upper)
            .or(self.pieces.last())?;
        p.mean.map(|_| p.value_at(u))
    }
}

impl Piece {
    /// The piece's polynomial at u (its nodes' interpolant; defined pieces only).
    pub fn value_at(&self, u: f64) -> f64 {
        self.grid_at(&[u])[0]
    }

    /// The piece's polynomial at the midpoints of `cells` equal cells of its interval
    /// (its interpolant built once).
    pub fn grid(&self, cells: usize) -> Vec<f64> {
        let w = self.upper - self.lower;
        let us: Vec<f64> = (0..cells)
            .map(|k| self.lower + w * (k as f64 + 0.5) / cells as f64)
            .collect();
        self.grid_at(&us)
    }

    fn grid_at(&self, us: &[f64]) -> Vec<f64> {
        let v: Vec<f64> = self.values.iter().map(|v| v.unwrap_or(f64::NAN)).collect();
        let poly = Barycentric::new(&self.nodes);
        us.iter()
            .map(|u| poly.eval(&v, u.clamp(self.lower, self.upper)))
            .collect()
    }
}

/// Resolves one line of `f` (a function of u in (0, 1)), evaluating in parallel where
/// the points are independent (the scan, each rule).
pub fn resolve_line<E, F>(f: &F, options: &LineOptions) -> Result<Line, LineError<E>>
where
    F: Fn(f64) -> Result<Sample, E> + Sync,
    E: Send + std::fmt::Display,
{
    // Every value is kept: nested rules, a line resolved again after a stray label and
    // the pieces whose bounds did not move ask for the same points again.
    let memo: std::sync::Mutex<std::collections::HashMap<u64, Sample>> = Default::default();
    let count = std::sync::atomic::AtomicUsize::new(0);
    let eval = |u: f64| -> Result<Sample, LineError<E>> {
        if let Some(s) = memo.lock().ok().and_then(|m| m.get(&u.to_bits()).cloned()) {
            return Ok(s);
        }
        let n = count.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
        if n >= options.max_evaluations {
            return Err(LineError::Budget(options.max_evaluations));
        }
        let s = f(u).map_err(LineError::Function)?;
        if let Ok(mut m) = memo.lock() {
            m.insert(u.to_bits(), s.clone());
        }
        Ok(s)
    };
    let n = options.scan.max(2);
    let scan_u: Vec<f64> = (0..n).map(|i| (i as f64 + 0.5) / n as f64).collect();
    let scan: Vec<Sample> = scan_u
        .par_iter()
        .map(|&u| eval(u))
        .collect::<Result<_, _>>()?;
    // A bracket is narrow enough once assigning it to the wrong side could move the
    // line's integral by less than the tolerance times the scan's mean |value|.
    let defined: Vec<f64> = scan.iter().filter_map(|s| s.value).collect();
    let value_tolerance = options.tolerance * defined.iter().map(|v| v.abs()).sum::<f64>()
        / defined.len().max(1) as f64;
    // The pieces' second moments converge about the scan's mean, to the tolerance
    // times the scan's spread: a variance small against the mean square still gets
    // its digits.
    let center = defined.iter().sum::<f64>() / defined.len().max(1) as f64;
    let spread =
        defined.iter().map(|v| (v - center).powi(2)).sum::<f64>() / defined.len().max(1) as f64;
    let scale = Scale {
        center,
        spread: spread.max(f64::MIN_POSITIVE),
    };
    let mut known: Vec<(f64, String)> = scan_u
        .iter()
        .zip(&scan)
        .map(|(u, s)| (*u, s.label.clone()))
        .collect();
    loop {
        let boundaries = locate_all(&known, &eval, options.location_tolerance, value_tolerance)?;
        let pieces = pieces_between(&known, &boundaries);
        match integrate_pieces(&pieces, &eval, options, scale)? {
            Ok(pieces) => {
                return Ok(Line {
                    pieces,
                    boundaries,
                    evaluations: count.load(std::sync::atomic::Ordering::SeqCst),
                    center,
                });
            }
            Err(stray) => {
                // a node with another label: add it to what is known, locate again
                known.push(stray);
                known.sort_by(|a, b| a.0.total_cmp(&b.0));
            }
        }
    }
}

/// Every boundary between consecutive known points of different labels.
fn locate_all<E: std::fmt::Display>(
    known: &[(f64, String)],
    eval: &(dyn Fn(f64) -> Result<Sample, LineError<E>> + Sync),
    tol: f64,
    value_tol: f64,
) -> Result<Vec<Boundary>, LineError<E>> {
    let mut out = Vec::new();
    for w in known.windows(2) {
        if w[0].1 != w[1].1 {
            let tols = [tol, value_tol];
            out.extend(locate(eval, w[0].0, &w[0].1, w[1].0, &w[1].1, tols)?);
        }
    }
    Ok(out)
}

/// The boundaries in (a, b) between label `la` at a and `lb` at b, by bisection on the
/// label (a third label at a midpoint splits the search), until the bracket is
/// narrower than `tol[0]` or, where both ends have values, its width times the values'
/// difference is below `tol[1]` (a kink needs far fewer steps than a jump).
fn locate<E: std::fmt::Display>(
    eval: &(dyn Fn(f64) -> Result<Sample, LineError<E>> + Sync),
    a: f64,
    la: &str,
    b: f64,
    lb: &str,
    tols: [f64; 2],
) -> Result<Vec<Boundary>, LineError<E>> {
    let tol = tols[0];
    // Both ends were evaluated before: their values come from the memo.
    let (va, vb) = (eval(a)?.value, eval(b)?.value);
    let small = matches!((va, vb), (Some(x), Some(y)) if (b - a) * (x - y).abs() <= tols[1]);
    let boundary = |limited: Option<String>| Boundary {
        location: 0.5 * (a + b),
        uncertainty: 0.5 * (b - a),
        below: la.to_string(),
        above: lb.to_string(),
        limited,
    };
    if b - a <= tol || small {
        return Ok(vec![boundary(None)]);
    }
    // The midpoint, or where the function fails there, a point off the middle: the
    // failure may be confined to a neighbourhood of a degenerate point that is narrower
    // than the bracket.
    let mut split = None;
    let mut failure = None;
    for t in [0.5, 0.3, 0.7] {
        match eval(a + t * (b - a)) {
            Ok(s) => {
                split = Some((a + t * (b - a), s.label));
                break;
            }
            Err(LineError::Function(e)) => failure = Some(e.to_string()),
            Err(e) => return Err(e),
        }
    }
    let Some((m, lm)) = split else {
        return Ok(vec![boundary(failure)]);
    };
    if lm == la {
        locate(eval, m, la, b, lb, tols)
    } else if lm == lb {
        locate(eval, a, la, m, lb, tols)
    } else {
        let mut left = locate(eval, a, la, m, &lm, tols)?;
        left.extend(locate(eval, m, &lm, b, lb, tols)?);
        Ok(left)
    }
}

/// The pieces' intervals and labels from the boundaries (the first piece takes the
/// label of the first known point).
fn pieces_between(known: &[(f64, String)], boundaries: &[Boundary]) -> Vec<(f64, f64, String)> {
    let mut out = Vec::new();
    let mut lower = 0.0;
    let mut label = known.first().map(|k| k.1.clone()).unwrap_or_default();
    for b in boundaries {
        out.push((lower, b.location, label.clone()));
        lower = b.location;
        label = b.above.clone();
    }
    out.push((lower, 1.0, label));
    out
}

/// A stray node: (u, its label) where a piece's rule met another label.
type Stray = (f64, String);

/// The scale of a line's values: the center the second moments are taken about, and the
/// spread their tolerance is relative to.
#[derive(Debug, Clone, Copy)]
struct Scale {
    center: f64,
    spread: f64,
}

/// Each piece by rules of increasing order; Err(stray) where a node's label is not the
/// piece's.
fn integrate_pieces<E>(
    pieces: &[(f64, f64, String)],
    eval: &(dyn Fn(f64) -> Result<Sample, LineError<E>> + Sync),
    options: &LineOptions,
    scale: Scale,
) -> Result<Result<Vec<Piece>, Stray>, LineError<E>>
where
    E: Send,
{
    let mut out = Vec::with_capacity(pieces.len());
    for (lower, upper, label) in pieces {
        match integrate_piece((*lower, *upper), label, eval, options, scale)? {
            Ok(p) => out.push(p),
            Err(stray) => return Ok(Err(stray)),
        }
    }
    Ok(Ok(out))
}

fn integrate_piece<E>(
    (lower, upper): (f64, f64),
    label: &str,
    eval: &(dyn Fn(f64) -> Result<Sample, LineError<E>> + Sync),
    options: &LineOptions,
    scale: Scale,
) -> Result<Result<Piece, Stray>, LineError<E>>
where
    E: Send,
{
    let c = scale.center;
    let mut last: Option<Piece> = None;
    for &order in &options.orders {
        let rule: Rule1d = fejer2(order);
        let width = upper - lower;
        let nodes: Vec<f64> = rule.nodes.iter().map(|t| lower + width * t).collect();
        let samples: Vec<Sample> = nodes
            .par_iter()
            .map(|&u| eval(u))
            .collect::<Result<_, _>>()?;
        if let Some((u, s)) = nodes.iter().zip(&samples).find(|(_, s)| s.label != label) {
            return Ok(Err((*u, s.label.clone())));
        }
        let values: Vec<Option<f64>> = samples.iter().map(|s| s.value).collect();
        let defined = values.iter().all(Option::is_some);
        let (mean, mean_square) = if defined {
            let m: f64 = rule
                .weights
                .iter()
                .zip(&values)
                .map(|(w, v)| w * v.unwrap_or(0.0))
                .sum();
            let q: f64 = rule
                .weights
                .iter()
                .zip(&values)
                .map(|(w, v)| w * v.unwrap_or(0.0).powi(2))
                .sum();
            (Some(m), Some(q))
        } else {
            (None, None)
        };
        // E[(f - c)^2] = E[f^2] - 2 c E[f] + c^2: its change from the previous order
        let centered = |m: f64, q: f64| q - 2.0 * c * m;
        let error = match (&last, mean, mean_square) {
            (Some(p), Some(m), Some(q)) => {
                let (pm, pq) = (p.mean.unwrap_or(m), p.mean_square.unwrap_or(q));
                [(m - pm).abs(), (centered(m, q) - centered(pm, pq)).abs()]
            }
            (None, Some(_), Some(_)) => [f64::INFINITY; 2],
            _ => [0.0; 2],
        };
        let converged = match mean {
            Some(m) => {
                error[0] <= options.tolerance * m.abs().max(scale.spread.sqrt())
                    && error[1] <= options.tolerance * scale.spread
            }
            None => true,
        };
        let piece = Piece {
            lower,
            upper,
            label: label.to_string(),
            weights: rule.weights.iter().map(|w| w * width).collect(),
            nodes,
            values,
            mean,
            mean_square,
            error,
            converged,
        };
        if converged {
            return Ok(Ok(piece));
        }
        last = Some(piece);
    }
    Ok(Ok(last.expect("at least one order")))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A kink and a jump at known places: each located within its bracket, the moments
    /// within their error estimate, below 1e-5 (each piece a polynomial of low degree;
    /// the estimate bounds what the brackets can cause).
    #[test]
    fn kink_and_jump_are_located_and_integrated() {
        let (k, j) = (0.3141592653589793, 0.7182818284590452);
        let f = |u: f64| -> Result<Sample, String> {
            let (value, label) = if u < k {
                (1.0 + u, "a")
            } else if u < j {
                (1.0 + k + 2.0 * (u - k), "b")
            } else {
                (5.0 - u * u, "c")
            };
            Ok(Sample {
                value: Some(value),
                label: label.into(),
            })
        };
        let line = resolve_line(&f, &LineOptions::default()).unwrap();
        assert_eq!(line.boundaries.len(), 2);
        // Each within its bracket; the kink's bracket wider (its values meet there).
        let (bk, bj) = (&line.boundaries[0], &line.boundaries[1]);
        assert!((bk.location - k).abs() <= bk.uncertainty && bk.uncertainty < 1e-3);
        assert!((bj.location - j).abs() <= bj.uncertainty && bj.uncertainty < 1e-6);
        // exact: int_0^k (1+u) + int_k^j (1+k+2(u-k)) + int_j^1 (5-u^2)
        let exact = (k + k * k / 2.0)
            + ((1.0 + k) * (j - k) + (j - k).powi(2))
            + (5.0 * (1.0 - j) - (1.0 - j.powi(3)) / 3.0);
        let (m, e) = line.moments();
        assert!(
            (m[0] - exact).abs() <= e[0],
            "{} vs {exact} (+- {})",
            m[0],
            e[0]
        );
        assert!(e[0] < 1e-5);
        assert!(line.evaluations < 150, "{}", line.evaluations);
    }

    /// A boundary the scan misses (a label inside one scan cell, between its points
    /// 0.611 and 0.722) is found by the rule's nodes (the 7-point rule's 0.691) and
    /// located. (A feature no node of the scan or of the rules reaches stays unseen.)
    #[test]
    fn a_missed_boundary_is_found_by_the_rule() {
        let f = |u: f64| -> Result<Sample, String> {
            let inside = (0.68..0.70).contains(&u);
            Ok(Sample {
                value: Some(if inside { 10.0 } else { u }),
                label: if inside { "narrow" } else { "wide" }.into(),
            })
        };
        let line = resolve_line(&f, &LineOptions::default()).unwrap();
        assert_eq!(line.boundaries.len(), 2, "{:?}", line.boundaries);
        let (m, e) = line.moments();
        let exact = 0.5 - (0.70f64.powi(2) - 0.68f64.powi(2)) / 2.0 + 10.0 * 0.02;
        assert!(
            (m[0] - exact).abs() <= e[0] && e[0] < 1e-5,
            "{} vs {exact}",
            m[0]
        );
    }

    /// An undefined piece counts in no moment, and its probability is reported.
    #[test]
    fn undefined_pieces_are_excluded() {
        let f = |u: f64| -> Result<Sample, String> {
            Ok(if u < 0.25 {
                Sample {
                    value: None,
                    label: "none".into(),
                }
            } else {
                Sample {
                    value: Some(2.0),
                    label: "some".into(),
                }
            })
        };
        let line = resolve_line(&f, &LineOptions::default()).unwrap();
        assert!((line.defined_probability() - 0.75).abs() < 1e-8);
        assert!((line.moments().0[0] - 1.5).abs() < 1e-7);
    }
}
