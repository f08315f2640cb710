//! Inputs that would have no effect, found from the declaration alone: a condition on a column
//! that a run never fills or never changes, a set of segments that flies with no aerodynamic
//! configuration, an attitude programme the built-in flight software could not fly. Each is
//! said with what would make it act: `validate` and `run` warn of the first two, and a run at a
//! granularity with attitude dynamics refuses the third.

use super::run::Fidelity;
use super::schema::AtmosphereSpec;
use super::{Condition, Quantity, Trigger, Vehicle};

/// The flight computer's own columns: NaN wherever no flight software flies.
const COMPUTER_COLUMNS: [&str; 10] = [
    "pitch_error_deg",
    "yaw_error_deg",
    "roll_error_deg",
    "nav_dx_m",
    "nav_dy_m",
    "nav_dz_m",
    "nav_dvx_m_s",
    "nav_dvy_m_s",
    "nav_dvz_m_s",
    "lateral_yaw_deg",
];

impl Vehicle {
    /// Whether a run of this vehicle at `fidelity` is flown by a flight computer: a granularity
    /// with attitude dynamics and a declared `[computer]`.
    pub fn flies_computer(&self, fidelity: Fidelity) -> bool {
        fidelity != Fidelity::PointMass && self.computer.is_some()
    }

    /// Why the column `name` can never cross a threshold in a run at `fidelity` (a flight
    /// computer flying it or not, `computer`): it is NaN there, or constant for this vehicle;
    /// `None` when it may move.
    pub fn inert_column(&self, name: &str, fidelity: Fidelity, computer: bool) -> Option<String> {
        if COMPUTER_COLUMNS.contains(&name) && !computer {
            return Some(format!(
                "only a flight computer fills `{name}` (a rigid-body or multibody run of a vehicle with [computer]); at the {} {}it is NaN",
                fidelity.name(),
                if self.computer.is_none() {
                    "of a vehicle without [computer] "
                } else {
                    ""
                }
            ));
        }
        let no_flow = self.engines.is_empty();
        let separates = self.sequence.iter().any(|e| !e.separate.is_empty());
        let no_air = self.environment_atmosphere() == AtmosphereSpec::None;
        match name {
            "cutoff_to_go_m" if self.computer.as_ref().and_then(|c| c.cutoff).is_none() => {
                Some("`cutoff_to_go_m` is NaN without cut-off gains (declare computer.guidance.cutoff_gains)".into())
            }
            "pitch_program_deg" | "yaw_program_deg" | "roll_program_deg"
                if self.guidance.is_none() =>
            {
                Some(format!(
                    "`{name}` is NaN without an attitude programme (declare [computer.guidance] pitch_program)"
                ))
            }
            "thrust_n" if no_flow => Some("the vehicle has no engine: `thrust_n` is 0 throughout".into()),
            "mass_kg" if no_flow && !separates => Some(
                "the vehicle has no engine and separates nothing: `mass_kg` never changes".into(),
            ),
            "dynamic_pressure_pa" | "mach" if no_air => Some(format!(
                "the environment has no atmosphere: `{name}` is 0 throughout"
            )),
            _ => None,
        }
    }

    fn environment_atmosphere(&self) -> AtmosphereSpec {
        self.spec.environment.atmosphere
    }

    /// The declared events whose condition can never fire at `fidelity` (a flight computer
    /// flying it or not, `computer`), each said with why: (event name, reason).
    pub fn inert_conditions(&self, fidelity: Fidelity, computer: bool) -> Vec<(String, String)> {
        self.sequence
            .iter()
            .filter_map(|e| {
                let Trigger::When(Condition::Above(q, _) | Condition::Below(q, _)) = &e.trigger
                else {
                    return None;
                };
                let Quantity::Column(i) = q else {
                    return None;
                };
                let name = super::run::TRAJECTORY_COLUMNS[*i];
                self.inert_column(name, fidelity, computer)
                    .map(|why| (e.name.clone(), why))
            })
            .collect()
    }

    /// The sets of segments that fly together over the declared sequence, as its separations
    /// regroup them in declaration order: (the event that made them — `None` at the start —,
    /// the sets, the vehicle proper's first; each sorted).
    pub fn flying_sets(&self) -> Vec<(Option<String>, Vec<Vec<usize>>)> {
        let mut holding = vec![true; self.joints.len()];
        let mut out = vec![(None, self.sets_held_by(&holding))];
        for e in &self.sequence {
            if e.separate.is_empty() {
                continue;
            }
            for &j in &e.separate {
                holding[j] = false;
            }
            out.push((Some(e.name.clone()), self.sets_held_by(&holding)));
        }
        out
    }

    /// The sets of segments the joints that `holding` keep together: the one with the
    /// payload segment first, the others in the order of their lowest segment.
    pub(super) fn sets_held_by(&self, holding: &[bool]) -> Vec<Vec<usize>> {
        let n = self.segments.len();
        let mut group: Vec<usize> = (0..n).collect();
        fn root(g: &mut [usize], mut i: usize) -> usize {
            while g[i] != i {
                i = g[i];
            }
            i
        }
        for (j, joint) in self.joints.iter().enumerate() {
            if holding[j] {
                let (a, b) = (
                    root(&mut group, joint.parent),
                    root(&mut group, joint.child),
                );
                group[a.max(b)] = a.min(b);
            }
        }
        let mut sets: Vec<Vec<usize>> = Vec::new();
        let mut roots: Vec<usize> = Vec::new();
        for s in 0..n {
            let r = root(&mut group, s);
            match roots.iter().position(|&x| x == r) {
                Some(k) => sets[k].push(s),
                None => {
                    roots.push(r);
                    sets.push(vec![s]);
                }
            }
        }
        let proper = sets
            .iter()
            .position(|s| s.contains(&self.payload_segment))
            .unwrap_or(0);
        let first = sets.remove(proper);
        std::iter::once(first).chain(sets).collect()
    }

    /// The sets of segments that fly through air at `fidelity` with no aerodynamic
    /// configuration describing them: (the event from which they fly — `None` from the
    /// start —, whether it is the vehicle proper, the segments' names). The vehicle proper
    /// flies at every granularity, a spent body only at the multibody. None without air.
    pub fn sets_without_aero(
        &self,
        fidelity: Fidelity,
    ) -> Vec<(Option<String>, bool, Vec<String>)> {
        if self.environment_atmosphere() == AtmosphereSpec::None {
            return Vec::new();
        }
        let mut out: Vec<(Option<String>, bool, Vec<String>)> = Vec::new();
        let mut seen: Vec<Vec<usize>> = Vec::new();
        for (from, sets) in self.flying_sets() {
            for (k, set) in sets.iter().enumerate() {
                let proper = k == 0;
                if (!proper && fidelity != Fidelity::Multibody) || seen.contains(set) {
                    continue;
                }
                seen.push(set.clone());
                if !self.aero.iter().any(|a| a.describes(set)) {
                    let names = set.iter().map(|&s| self.segments[s].name.clone()).collect();
                    out.push((from.clone(), proper, names));
                }
            }
        }
        out
    }

    /// What the built-in flight software lacks to fly the declared attitude programme at a
    /// granularity with attitude dynamics (empty when it can fly it, or without `[computer]`):
    /// the IMU it navigates on, its attitude control, an allocation to the engines.
    pub fn programme_gaps(&self) -> Vec<&'static str> {
        let Some(c) = &self.computer else {
            return Vec::new();
        };
        let mut gaps = Vec::new();
        if self.imus.is_empty() {
            gaps.push("an IMU to navigate on ([sensors.NAME] with kind = \"imu\")");
        }
        if c.gains.is_none() {
            gaps.push("attitude control ([computer.control] with its gains table)");
        }
        if c.allocations.is_empty() {
            gaps.push(
                "an allocation of the control to the engines' swing angles ([computer.allocation.NAME])",
            );
        }
        gaps
    }

    /// The warnings of a run at `fidelity` about what it would leave without effect: the
    /// conditions it cannot fire and the sets that fly through air with no aerodynamics.
    pub fn run_no_op_warnings(&self, fidelity: Fidelity) -> Vec<String> {
        let computer = self.flies_computer(fidelity);
        let mut out: Vec<String> = self
            .inert_conditions(fidelity, computer)
            .into_iter()
            .map(|(e, why)| {
                format!(
                    "event `{e}` can never fire in a {} run: {why}",
                    fidelity.name()
                )
            })
            .collect();
        out.extend(
            self.sets_without_aero(fidelity)
                .into_iter()
                .map(|(from, proper, names)| aero_warning(from, proper, &names)),
        );
        out
    }

    /// The same warnings for `validate`, over every granularity: a condition that can never
    /// fire (at all of them, or at those named), a set that flies with no aerodynamics (the
    /// vehicle proper; a spent body at the multibody), a programme a rigid-body or multibody
    /// run refuses.
    pub fn no_op_warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        let all = [
            Fidelity::PointMass,
            Fidelity::RigidBody,
            Fidelity::Multibody,
        ];
        for e in &self.sequence {
            let mut never: Vec<(&str, String)> = Vec::new();
            for f in all {
                if let Some((_, why)) = self
                    .inert_conditions(f, self.flies_computer(f))
                    .into_iter()
                    .find(|(n, _)| *n == e.name)
                {
                    never.push((f.name(), why));
                }
            }
            match never.len() {
                0 => {}
                3 if never.iter().all(|(_, w)| *w == never[0].1) => {
                    out.push(format!("event `{}` can never fire: {}", e.name, never[0].1))
                }
                _ => {
                    let at: Vec<&str> = never.iter().map(|(f, _)| *f).collect();
                    out.push(format!(
                        "event `{}` can never fire at {}: {}",
                        e.name,
                        at.join(", "),
                        never[0].1
                    ));
                }
            }
        }
        for (from, proper, names) in self.sets_without_aero(Fidelity::Multibody) {
            out.push(aero_warning(from, proper, &names));
        }
        let gaps = self.programme_gaps();
        if !gaps.is_empty() {
            out.push(format!(
                "[computer] declares an attitude programme its flight software cannot fly: it lacks {}; a rigid-body or multibody run is refused (the point mass flies the programme as its attitude)",
                gaps.join(", ")
            ));
        }
        out
    }
}

fn aero_warning(from: Option<String>, proper: bool, names: &[String]) -> String {
    let when = from.map_or("from the start".to_string(), |e| format!("from `{e}` on"));
    let what = if proper {
        "the vehicle proper".to_string()
    } else {
        "a spent body (multibody)".to_string()
    };
    let list = names
        .iter()
        .map(|n| format!("\"{n}\""))
        .collect::<Vec<_>>()
        .join(", ");
    format!(
        "{what} flies as the set [{}] {when} with no aerodynamic configuration: it feels no air; declare an [aero.NAME] with [{list}] among its `stacks`",
        names.join(", ")
    )
}
