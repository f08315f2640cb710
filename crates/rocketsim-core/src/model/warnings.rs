//! What `validate` warns of: a vehicle that loads and flies, but not as its author may think.

use super::{Trigger, Vehicle};

/// The Mach numbers the static margin is reported at.
const MARGIN_MACH: [f64; 8] = [0.3, 0.6, 0.9, 1.2, 1.5, 2.0, 3.0, 5.0];

impl Vehicle {
    /// The lift-off stack's static margin at each of a few Mach numbers: (Mach, m; positive
    /// when the centre of pressure is behind the centre of mass). Empty without aerodynamics
    /// for the whole stack or without a normal force.
    pub fn static_margins(&self) -> Vec<(f64, f64)> {
        let all: Vec<usize> = (0..self.segments.len()).collect();
        let full: Vec<f64> = self.tanks.iter().map(|t| t.initial_propellant_kg).collect();
        MARGIN_MACH
            .iter()
            .filter_map(|&m| self.static_margin_m(&all, &full, m).map(|x| (m, x)))
            .collect()
    }

    /// The static margin of the set `segments` at Mach `mach`, with its tanks holding
    /// `propellant_kg` (per tank), m ([`crate::parts::aero::AeroModel::static_margin_m`] of
    /// the set's configuration about its centre of mass). `None` without a configuration for
    /// the set or without a normal force.
    pub fn static_margin_m(
        &self,
        segments: &[usize],
        propellant_kg: &[f64],
        mach: f64,
    ) -> Option<f64> {
        let model = self.aero.iter().find(|a| a.describes(segments))?;
        let on = model.acts_on.unwrap_or_else(|| self.root_of(segments));
        let cg = self.stack_mass_properties(segments, propellant_kg).cg_m;
        model.static_margin_m(mach, &cg, &self.aero_moment_point(model, on, &cg))
    }

    /// Where a configuration's moment is taken, stack frame, m: its declared point on the
    /// segment `on` it acts on, or the centre of mass `cg_m`.
    pub fn aero_moment_point(
        &self,
        model: &crate::parts::aero::AeroModel,
        on: usize,
        cg_m: &crate::na::Vector3<f64>,
    ) -> crate::na::Vector3<f64> {
        match model.moment_reference {
            crate::parts::aero::MomentReference::Point(p) => {
                self.segments[on].origin_in_stack_m + p
            }
            crate::parts::aero::MomentReference::CentreOfMass => *cg_m,
        }
    }

    /// The time an event fires at if its trigger is a time (or a chain of delays from one), s.
    fn scheduled_time(&self, i: usize) -> Option<f64> {
        let mut t = 0.0;
        let mut k = i;
        // A chain longer than the sequence loops (refused elsewhere): give up on it.
        for _ in 0..=self.sequence.len() {
            // An event after a watched one (a depletion) has no time known before the flight.
            match &self.sequence.get(k)?.trigger {
                Trigger::At(at) => return Some(t + at),
                Trigger::After { event, delay_s } => {
                    t += delay_s;
                    k = *event;
                }
                Trigger::When(_) => return None,
            }
        }
        None
    }

    /// What a user would want to know before flying it: sequence events that cannot fire
    /// within the run, faults with no flight computer to act on, and a lift-off stack whose
    /// centre of pressure is ahead of its centre of mass (statically unstable: only its control
    /// holds it).
    pub fn warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        for (i, e) in self.sequence.iter().enumerate() {
            if let Some(t) = self.scheduled_time(i)
                && t > self.sim.end_s
            {
                out.push(format!(
                    "sequence event `{}` is due at {t} s, after the run ends ({} s, simulation.end_s): it never fires",
                    e.name, self.sim.end_s
                ));
            }
        }
        if !self.faults.is_empty() && (self.computer.is_none() || self.network.is_none()) {
            out.push(format!(
                "{} fault{} declared, but the vehicle has no flight computer with buses for them to act on: they change nothing",
                self.faults.len(),
                if self.faults.len() == 1 { "" } else { "s" }
            ));
        }
        let unstable: Vec<String> = self
            .static_margins()
            .iter()
            .filter(|(_, x)| *x < 0.0)
            .map(|(m, x)| format!("{x:.2} m at Mach {m}"))
            .collect();
        out.extend(self.no_op_warnings());
        out.extend(self.geometry_warnings());
        if !unstable.is_empty() {
            out.push(format!(
                "at lift-off the centre of pressure is ahead of the centre of mass (statically unstable, only the control system holds it): static margin {}",
                unstable.join(", ")
            ));
        }
        out
    }
}
