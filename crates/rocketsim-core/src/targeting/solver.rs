//! The solver: POST's projected-gradient method with a Newton (minimum-norm, Levenberg–
//! Marquardt damped) correction, on finite-difference Jacobians.
//!
//! Reference: G. L. Brauer, D. E. Cornick, R. Stevenson, "Capabilities and applications of the
//! Program to Optimize Simulated Trajectories (POST)", NASA CR-2770 (1977), §"Optimization":
//! each iteration linearises the active constraints c(u) (the goals, and the path limits that
//! are violated or at their bound), takes the correction Δu_c = −Jᵀ(JJᵀ)⁻¹c that removes
//! their error to first order with the least change of the parameters, and, with an
//! objective, adds the steepest-descent step projected on the constraints' tangent space,
//! Δu_o = −α(I − Jᵀ(JJᵀ)⁻¹J)∇f. Here the inverse is damped (JJᵀ + δI), δ and a trust radius
//! adapting to whether a step lowered the merit function |f| + ρ·Σ|violation| (an exact
//! penalty, K. Madsen, H. B. Nielsen, O. Tingleff, "Methods for non-linear least squares
//! problems", 2004, §3.2 for the damping's update); the path limits whose multipliers say
//! they hold the objective back no longer are dropped from the active set (Nocedal & Wright,
//! Numerical Optimization, 2006, §16.5).
//!
//! Everything here is in scaled quantities: a parameter in units of its scale, a goal's or
//! limit's error in units of its tolerance (so |c| ≤ 1 is met), the objective in units of its
//! scale (to be minimised).

use crate::na::{DMatrix, DVector};

/// One flight's measures, scaled.
#[derive(Debug, Clone, PartialEq)]
pub struct Measures {
    /// Goal errors over their tolerances (met: |c| ≤ 1).
    pub goals: Vec<f64>,
    /// Path-limit excess over their tolerances (met: ≤ 1; ≤ 0 is within the limit).
    pub limits: Vec<f64>,
    /// The objective over its scale, to be minimised (None without an objective).
    pub objective: Option<f64>,
}

impl Measures {
    /// Whether every goal and limit is met.
    pub fn feasible(&self) -> bool {
        self.goals.iter().all(|c| c.abs() <= 1.0) && self.limits.iter().all(|g| *g <= 1.0)
    }

    /// The largest error left: of the goals (|c|) and the limits (excess above 0).
    pub fn worst(&self) -> f64 {
        (self.goals.iter().map(|c| c.abs()))
            .chain(self.limits.iter().map(|g| g.max(0.0)))
            .fold(0.0, f64::max)
    }

    fn violation(&self) -> f64 {
        self.goals.iter().map(|c| c.abs()).sum::<f64>()
            + self.limits.iter().map(|g| g.max(0.0)).sum::<f64>()
    }
}

/// What the solver asks of the problem: the measures at points of the scaled parameters, all
/// of a batch evaluated at once (in parallel by the caller); a point whose flight fails gives
/// an error, which the solver treats as a step too far.
pub trait Evaluate {
    /// The measures at each point.
    fn evaluate(&self, points: &[Vec<f64>]) -> Vec<Result<Measures, String>>;
}

/// One iteration, for the history and the progress line.
#[derive(Debug, Clone, PartialEq)]
pub struct Iteration {
    /// Its number, from 0 (the start).
    pub number: usize,
    /// The scaled parameters at its accepted point.
    pub point: Vec<f64>,
    /// The measures there.
    pub measures: Measures,
    /// Flights flown so far.
    pub flights: usize,
    /// The objective's slope along the active constraints there (0 without an objective).
    pub projected_gradient: f64,
}

/// How a solve ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Ending {
    /// Every goal and limit met (and, with an objective, its projected slope below the
    /// optimality tolerance).
    Converged,
    /// The iterations ran out: the best point found is kept.
    IterationLimit,
    /// No step lowers the merit function any more while goals or limits are unmet: there is
    /// no solution near, or within the bounds.
    Stalled,
    /// A flight the finite differences needed near the best point failed (the message).
    FlightFailed(String),
}

/// The solver's settings (scaled units).
#[derive(Debug, Clone)]
pub struct Settings {
    /// Lower bounds of the scaled parameters.
    pub lower: Vec<f64>,
    /// Upper bounds.
    pub upper: Vec<f64>,
    /// Iterations at most.
    pub max_iterations: usize,
    /// Largest projected objective slope at a solution.
    pub optimality: f64,
    /// Finite-difference step of each scaled parameter.
    pub fd_step: f64,
}

/// The goals', the limits' and the objective's derivatives by the scaled parameters.
type Jacobians = (DMatrix<f64>, DMatrix<f64>, DVector<f64>);

/// The finite-difference Jacobian of the measures at `u` (measures `m0` there), one flight per
/// parameter, all in one batch; a step that would leave the bounds is taken backwards.
fn jacobian(
    eval: &dyn Evaluate,
    u: &[f64],
    m0: &Measures,
    s: &Settings,
) -> Result<Jacobians, String> {
    let n = u.len();
    let mut steps: Vec<f64> = (0..n)
        .map(|k| {
            if u[k] + s.fd_step <= s.upper[k] {
                s.fd_step
            } else {
                -s.fd_step
            }
        })
        .collect();
    let points: Vec<Vec<f64>> = (0..n)
        .map(|k| {
            let mut p = u.to_vec();
            p[k] += steps[k];
            p
        })
        .collect();
    let mut results = eval.evaluate(&points);
    // A flight that fails one way (an event that no longer fires) is tried the other way.
    let failed: Vec<usize> = (0..n).filter(|&k| results[k].is_err()).collect();
    if !failed.is_empty() {
        let again: Vec<Vec<f64>> = failed
            .iter()
            .map(|&k| {
                let mut p = u.to_vec();
                p[k] -= steps[k];
                p
            })
            .collect();
        for (&k, r) in failed.iter().zip(eval.evaluate(&again)) {
            if r.is_ok() {
                steps[k] = -steps[k];
                results[k] = r;
            }
        }
    }
    let mut jc = DMatrix::zeros(m0.goals.len(), n);
    let mut jg = DMatrix::zeros(m0.limits.len(), n);
    let mut gf = DVector::zeros(n);
    for (k, r) in results.into_iter().enumerate() {
        let m = r.map_err(|e| format!("the flight with free parameter {k} moved by a thousandth of its scale failed either way: {e}"))?;
        for i in 0..m0.goals.len() {
            jc[(i, k)] = (m.goals[i] - m0.goals[i]) / steps[k];
        }
        for j in 0..m0.limits.len() {
            jg[(j, k)] = (m.limits[j] - m0.limits[j]) / steps[k];
        }
        if let (Some(a), Some(b)) = (m.objective, m0.objective) {
            gf[k] = (a - b) / steps[k];
        }
    }
    Ok((jc, jg, gf))
}

/// The damped minimum-norm (or least-squares) solution of J·d = −r: d = −Jᵀ(JJᵀ + δI)⁻¹r,
/// the same as −(JᵀJ + δI)⁻¹Jᵀr, which also serves when J has more rows than columns.
fn correction(j: &DMatrix<f64>, r: &DVector<f64>, delta: f64) -> DVector<f64> {
    let n = j.ncols();
    if j.nrows() == 0 {
        return DVector::zeros(n);
    }
    let a = j.transpose() * j + DMatrix::identity(n, n) * delta;
    let b = -(j.transpose() * r);
    a.lu().solve(&b).unwrap_or_else(|| DVector::zeros(n))
}

/// The projection on the null space of `j` (rows: the active constraints' gradients), damped
/// as [`correction`], and the multipliers of `grad` on those rows.
fn project(j: &DMatrix<f64>, grad: &DVector<f64>, delta: f64) -> (DVector<f64>, DVector<f64>) {
    if j.nrows() == 0 {
        return (grad.clone(), DVector::zeros(0));
    }
    let m = j.nrows();
    let jjt = j * j.transpose() + DMatrix::identity(m, m) * delta.max(1e-12);
    let mu = jjt
        .lu()
        .solve(&(-(j * grad)))
        .unwrap_or_else(|| DVector::zeros(m));
    (grad + j.transpose() * &mu, mu)
}

fn merit(m: &Measures, rho: f64) -> f64 {
    m.objective.unwrap_or(0.0) + rho * m.violation()
}

/// Why a solve could not go on.
#[derive(Debug, Clone, PartialEq)]
pub enum SolveError {
    /// The flight at the start point, or one of its finite differences, failed.
    Flight(String),
    /// Free parameter k changes nothing the problem measures.
    Singular(usize),
}

/// Solves from `u0`: the history (the start first, one entry per accepted step) and how it
/// ended, or the error that stopped it.
pub fn solve(
    eval: &dyn Evaluate,
    u0: &[f64],
    s: &Settings,
    progress: &mut dyn FnMut(&Iteration),
) -> Result<(Vec<Iteration>, Ending), SolveError> {
    let n = u0.len();
    let mut u = u0.to_vec();
    let mut m = eval
        .evaluate(std::slice::from_ref(&u))
        .pop()
        .unwrap_or_else(|| Err("no evaluation".into()))
        .map_err(SolveError::Flight)?;
    let mut flights = 1;
    let mut history = Vec::new();
    let mut radius = 1.0f64;
    let mut delta = 1e-6f64;
    let has_objective = m.objective.is_some();
    let mut rho = 1.0f64;
    let mut alpha = 1.0f64;
    for number in 0..=s.max_iterations {
        let (jc, jg, gf) = match jacobian(eval, &u, &m, s) {
            Ok(j) => j,
            Err(e) if number == 0 => return Err(SolveError::Flight(e)),
            Err(e) => {
                // The point the last step reached is the best one, though it cannot be
                // differentiated.
                history.push(Iteration {
                    number,
                    point: u.clone(),
                    measures: m.clone(),
                    flights,
                    projected_gradient: f64::NAN,
                });
                return Ok((history, Ending::FlightFailed(e)));
            }
        };
        flights += n;
        if number == 0 {
            for k in 0..n {
                let moves = jc
                    .column(k)
                    .iter()
                    .chain(jg.column(k).iter())
                    .any(|x| *x != 0.0)
                    || gf[k] != 0.0;
                if !moves {
                    return Err(SolveError::Singular(k));
                }
            }
        }
        // The active set: every goal; the limits violated or within a tolerance of their
        // bound. Parameters at a bound and pushed outward are held (their columns zeroed).
        let mut active_limits: Vec<usize> = (0..m.limits.len())
            .filter(|&j| m.limits[j] > -1.0)
            .collect();
        let stack = |limits: &[usize]| {
            let rows = m.goals.len() + limits.len();
            let mut j = DMatrix::zeros(rows, n);
            let mut r = DVector::zeros(rows);
            for i in 0..m.goals.len() {
                j.set_row(i, &jc.row(i));
                r[i] = m.goals[i];
            }
            for (a, &l) in limits.iter().enumerate() {
                j.set_row(m.goals.len() + a, &jg.row(l));
                // A satisfied limit at its bound is held there, not pulled onto it.
                r[m.goals.len() + a] = m.limits[l].max(0.0);
            }
            (j, r)
        };
        let (mut j, mut r) = stack(&active_limits);
        // Hold the parameters at a bound that the step would push past it.
        let held = |d: &DVector<f64>, u: &[f64]| -> Vec<bool> {
            (0..n)
                .map(|k| (u[k] <= s.lower[k] && d[k] < 0.0) || (u[k] >= s.upper[k] && d[k] > 0.0))
                .collect()
        };
        let mut pg = DVector::zeros(n);
        if has_objective {
            // Drop the limits that are met and whose multiplier would have them pull the
            // objective the wrong way (they are not binding), and hold the parameters the
            // descent would push through a bound (bounds binding as limits do).
            let mut fixed = vec![false; n];
            loop {
                let mut jf = j.clone();
                let mut gff = gf.clone();
                for k in (0..n).filter(|&k| fixed[k]) {
                    jf.column_mut(k).fill(0.0);
                    gff[k] = 0.0;
                }
                let (mut p, mu) = project(&jf, &gff, delta);
                let drop = (0..active_limits.len())
                    .find(|&a| mu[m.goals.len() + a] < 0.0 && m.limits[active_limits[a]] <= 0.0);
                if let Some(a) = drop {
                    active_limits.remove(a);
                    (j, r) = stack(&active_limits);
                    continue;
                }
                for k in (0..n).filter(|&k| fixed[k]) {
                    p[k] = 0.0;
                }
                let h = held(&(-&p), &u);
                if let Some(k) = (0..n).find(|&k| h[k] && !fixed[k]) {
                    fixed[k] = true;
                    continue;
                }
                pg = p;
                rho = rho.max(2.0 * mu.iter().fold(0.0, |a: f64, x| a.max(x.abs())));
                break;
            }
        }
        let pg_norm = pg.norm();
        if number == 0 && pg_norm > 0.0 {
            // The first objective step moves the parameters by about one scale.
            alpha = 1.0 / pg_norm;
        }
        let it = Iteration {
            number,
            point: u.clone(),
            measures: m.clone(),
            flights,
            projected_gradient: pg_norm,
        };
        progress(&it);
        history.push(it);
        let converged = m.feasible() && (!has_objective || pg_norm <= s.optimality);
        if converged {
            return Ok((history, Ending::Converged));
        }
        if number == s.max_iterations {
            break;
        }
        // Steps until one lowers the merit, shrinking the trust radius each time. The
        // objective's step length `alpha` is a one-dimensional search along the projected
        // gradient, as POST's: each trial fits a parabola to the objective along it (its
        // slope −|P∇f|² known), whose minimum is the next length.
        let mut accepted = false;
        for _ in 0..16 {
            let mut jh = j.clone();
            let mut d = correction(&jh, &r, delta);
            let mut o = if has_objective {
                -pg.clone() * alpha
            } else {
                DVector::zeros(n)
            };
            let h = held(&(&d + &o), &u);
            if h.iter().any(|x| *x) {
                for (k, _) in h.iter().enumerate().filter(|(_, x)| **x) {
                    jh.column_mut(k).fill(0.0);
                    o[k] = 0.0;
                }
                d = correction(&jh, &r, delta);
                for (k, _) in h.iter().enumerate().filter(|(_, x)| **x) {
                    d[k] = 0.0;
                }
            }
            if d.norm() > radius {
                d *= radius / d.norm();
            }
            if o.norm() > radius {
                o *= radius / o.norm();
            }
            let step = &d + &o;
            let trial: Vec<f64> = (0..n)
                .map(|k| (u[k] + step[k]).clamp(s.lower[k], s.upper[k]))
                .collect();
            let mt = eval.evaluate(std::slice::from_ref(&trial)).pop();
            flights += 1;
            // The parabola's minimum along the objective's direction, from the change the
            // correction does not explain.
            let along = o.norm() / pg_norm.max(f64::MIN_POSITIVE);
            let best_alpha = |mt: &Measures| -> Option<f64> {
                let (f1, f0) = (mt.objective?, m.objective?);
                let slope = -pg_norm * pg_norm;
                let change = f1 - f0 - gf.dot(&d);
                let curvature = (change - slope * along) / (along * along);
                (along > 0.0 && curvature > 0.0).then(|| -slope / (2.0 * curvature))
            };
            match mt {
                Some(Ok(mt)) if merit(&mt, rho) < merit(&m, rho) => {
                    if has_objective {
                        alpha = best_alpha(&mt)
                            .map_or(alpha * 2.0, |a| a.clamp(along / 10.0, along * 10.0));
                    }
                    u = trial;
                    m = mt;
                    radius = (radius * 2.0).min(1e3);
                    delta = (delta / 3.0).max(1e-12);
                    accepted = true;
                    break;
                }
                Some(Ok(mt)) => {
                    alpha = best_alpha(&mt).map_or(along / 4.0, |a| a.min(along / 2.0));
                    radius /= 2.0;
                    delta *= 2.0;
                }
                _ => {
                    alpha = along / 4.0;
                    radius /= 4.0;
                    delta *= 2.0;
                }
            }
            if radius < 1e-10 {
                break;
            }
        }
        if !accepted {
            let it = Iteration {
                number: number + 1,
                point: u.clone(),
                measures: m.clone(),
                flights,
                projected_gradient: pg_norm,
            };
            history.push(it);
            // Optimal to the precision the flights allow, but not to the tolerance asked.
            return Ok((
                history,
                if m.feasible() {
                    Ending::Converged
                } else {
                    Ending::Stalled
                },
            ));
        }
    }
    Ok((history, Ending::IterationLimit))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A problem written in closed form.
    struct Analytic<F: Fn(&[f64]) -> Measures>(F);

    impl<F: Fn(&[f64]) -> Measures> Evaluate for Analytic<F> {
        fn evaluate(&self, points: &[Vec<f64>]) -> Vec<Result<Measures, String>> {
            points.iter().map(|p| Ok((self.0)(p))).collect()
        }
    }

    fn settings(n: usize) -> Settings {
        Settings {
            lower: vec![-10.0; n],
            upper: vec![10.0; n],
            max_iterations: 50,
            optimality: 1e-6,
            fd_step: 1e-7,
        }
    }

    #[test]
    fn newton_finds_the_root_of_a_square_nonlinear_system() {
        // x² + y² = 4 and y = eˣ − 1 meet at a point found by the analytic substitution's
        // root: the goals are met to their tolerance (1e-9 here).
        let tol = 1e-9;
        let e = Analytic(|u: &[f64]| Measures {
            goals: vec![
                (u[0] * u[0] + u[1] * u[1] - 4.0) / tol,
                (u[1] - (u[0].exp() - 1.0)) / tol,
            ],
            limits: vec![],
            objective: None,
        });
        let (h, end) = solve(&e, &[1.0, 0.5], &settings(2), &mut |_| {}).unwrap();
        assert_eq!(end, Ending::Converged);
        let u = &h.last().unwrap().point;
        assert!((u[0] * u[0] + u[1] * u[1] - 4.0).abs() < 1e-9);
        assert!((u[1] - (u[0].exp() - 1.0)).abs() < 1e-9);
    }

    #[test]
    fn an_objective_on_an_active_limit_reaches_the_kkt_point() {
        // Minimise (x − 2)² + (y − 1)² with x + y ≤ 1: the optimum is the projection of (2, 1)
        // on the line, (1, 0), where the limit is active.
        let tol = 1e-6;
        let e = Analytic(|u: &[f64]| Measures {
            goals: vec![],
            limits: vec![(u[0] + u[1] - 1.0) / tol],
            objective: Some((u[0] - 2.0).powi(2) + (u[1] - 1.0).powi(2)),
        });
        let (h, end) = solve(&e, &[0.0, 0.0], &settings(2), &mut |_| {}).unwrap();
        assert_eq!(end, Ending::Converged, "{h:?}");
        let u = &h.last().unwrap().point;
        assert!((u[0] - 1.0).abs() < 1e-4 && u[1].abs() < 1e-4, "{u:?}");
        assert!(u[0] + u[1] - 1.0 <= tol);
    }

    #[test]
    fn a_limit_that_holds_nothing_back_is_left_inactive() {
        // The same objective with x + y ≤ 5: the free optimum (2, 1) is inside.
        let e = Analytic(|u: &[f64]| Measures {
            goals: vec![],
            limits: vec![(u[0] + u[1] - 5.0) / 1e-6],
            objective: Some((u[0] - 2.0).powi(2) + (u[1] - 1.0).powi(2)),
        });
        let (h, end) = solve(&e, &[4.0, 0.9], &settings(2), &mut |_| {}).unwrap();
        assert_eq!(end, Ending::Converged);
        let u = &h.last().unwrap().point;
        assert!(
            (u[0] - 2.0).abs() < 1e-4 && (u[1] - 1.0).abs() < 1e-4,
            "{u:?}"
        );
    }

    #[test]
    fn bounds_that_exclude_the_root_stall_at_the_bound() {
        // x = 20 with x ≤ 10: no solution within the bounds; the best point is the bound.
        let e = Analytic(|u: &[f64]| Measures {
            goals: vec![(u[0] - 20.0) / 1e-3],
            limits: vec![],
            objective: None,
        });
        let (h, end) = solve(&e, &[0.0], &settings(1), &mut |_| {}).unwrap();
        assert_ne!(end, Ending::Converged);
        assert_eq!(h.last().unwrap().point, vec![10.0]);
    }

    #[test]
    fn a_parameter_that_changes_nothing_is_named() {
        let e = Analytic(|u: &[f64]| Measures {
            goals: vec![(u[0] - 1.0) / 1e-3],
            limits: vec![],
            objective: None,
        });
        assert_eq!(
            solve(&e, &[0.0, 0.0], &settings(2), &mut |_| {}).unwrap_err(),
            SolveError::Singular(1)
        );
    }
}
