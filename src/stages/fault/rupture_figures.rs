//! The figures of a rupture's summary: its velocity against the wave speeds (nominal, of the
//! lattice from its constants, and measured by a `wave-speed` stage among its needs) and its
//! outcome (`front::Outcome`), with where the front got to.

use super::front::{FrontFigures, Outcome, REACHED_SPACINGS, alternations};
use crate::analysis::lattice_waves::LatticeWaves;
use crate::analysis::rupture_front::{LineFit, regime};
use crate::tables::summary::Figures;

/// The wave speeds a `wave-speed` stage among the needs measured, m/s.
pub(super) struct MeasuredWaves {
    pub(super) p_compression: Option<f64>,
    pub(super) p_tension: Option<f64>,
    pub(super) s_compression: Option<f64>,
}

/// The rupture velocity and the wave speeds it is compared with.
pub(super) fn front_speed_figures(
    f: &mut Figures,
    front: &FrontFigures,
    barrier: bool,
    material: &crate::kernel::Material,
    waves: &LatticeWaves,
    measured: Option<&MeasuredWaves>,
) {
    // with a barrier the headline is the speed inside it (none if the front arrested first)
    let headline = if barrier { front.inside } else { front.before };
    let vr = headline.map(|h| h.slope).unwrap_or(f64::NAN);
    let vp = material.p_wave_speed();
    let fit =
        |h: Option<LineFit>, pick: fn(&LineFit) -> f64| h.as_ref().map(pick).unwrap_or(f64::NAN);
    f.number(
        "rupture_velocity_m_per_s",
        vr,
        "m/s",
        "Vr: the least-squares slope of the front over its steady part (inside the barrier if there is one)",
    )
    .key("Vr {}");
    f.number(
        "rupture_velocity_relative_error",
        fit(headline, LineFit::relative_error),
        "1",
        "the slope's standard error over the slope: how regular the front is, not how close Vr is to its dt -> 0 limit",
    );
    f.number(
        "vr_over_vp",
        vr / vp,
        "1",
        "Vr over the nominal P-wave speed (3.1.2a)",
    )
    .key("{} Vp")
    .digits(2);
    f.number(
        "vr_over_lattice_p_tension",
        vr / waves.p_tension,
        "1",
        "Vr over the lattice's P-wave speed in tension (pore springs only)",
    );
    f.number(
        "velocity_before_barrier_m_per_s",
        fit(front.before, |h| h.slope),
        "m/s",
        "the front's speed before the barrier (the whole fault without one)",
    );
    f.number(
        "velocity_in_barrier_m_per_s",
        fit(front.inside, |h| h.slope),
        "m/s",
        "the front's speed inside the barrier",
    );
    f.count(
        "fit_points",
        headline.map(|h| h.points).unwrap_or(0),
        "front advances the velocity fit used",
    );
    let p_measured = measured.and_then(|m| m.p_compression);
    let p_tension = measured.and_then(|m| m.p_tension);
    let nan = |v: Option<f64>| v.unwrap_or(f64::NAN);
    f.number(
        "measured_p_compression_m_per_s",
        nan(p_measured),
        "m/s",
        "P-wave speed in compression measured by the wave-speed stage among the needs (null without one)",
    );
    f.number(
        "measured_p_tension_m_per_s",
        nan(p_tension),
        "m/s",
        "P-wave speed in tension measured by the wave-speed stage among the needs (null without one)",
    );
    f.number(
        "vr_over_measured_p_compression",
        vr / nan(p_measured),
        "1",
        "Vr over the measured P-wave speed in compression",
    )
    .key("{} measured Vp")
    .digits(2);
    f.number(
        "vr_over_measured_p_tension",
        vr / nan(p_tension),
        "1",
        "Vr over the measured P-wave speed in tension (pore springs alone)",
    );
    let s_measured = measured.and_then(|m| m.s_compression);
    f.number(
        "measured_s_compression_m_per_s",
        nan(s_measured),
        "m/s",
        "S-wave speed in compression measured by the wave-speed stage among the needs (null without one)",
    );
    let mut label = regime(
        vr,
        s_measured.unwrap_or(waves.s_compression),
        p_measured.unwrap_or(waves.p_compression),
    )
    .to_string();
    if let Some(pt) = p_tension
        && vr.is_finite()
        && vr > pt
    {
        label.push_str(", faster than the measured tensile P-wave speed");
    }
    f.text(
        "regime",
        label,
        "Vr against the S- and P-wave speeds in compression (measured where a wave-speed stage is among the needs, else from the constants)",
    );
    wave_figures(f, material, waves);
}

/// The wave speeds a rupture velocity is compared with: the nominal Vp and the lattice's.
fn wave_figures(f: &mut Figures, material: &crate::kernel::Material, waves: &LatticeWaves) {
    let vp = material.p_wave_speed();
    f.number(
        "nominal_vp_m_per_s",
        vp,
        "m/s",
        "Vp the material's constants imply (3.1.2a)",
    );
    f.number(
        "lattice_p_compression_m_per_s",
        waves.p_compression,
        "m/s",
        "P-wave speed of the lattice in compression (element and pore springs)",
    );
    f.number(
        "lattice_p_tension_m_per_s",
        waves.p_tension,
        "m/s",
        "P-wave speed of the lattice in tension (pore springs only)",
    );
    f.number(
        "lattice_s_compression_m_per_s",
        waves.s_compression,
        "m/s",
        "S-wave speed of the lattice in compression",
    );
    f.number(
        "lattice_s_tension_m_per_s",
        waves.s_tension,
        "m/s",
        "S-wave speed of the lattice in tension",
    );
}

/// Where the fault ends for its front and how the run ended.
pub(super) struct End {
    /// x of the last breakable pore spring before the end columns, m.
    pub(super) last_breakable: f64,
    /// The element spacing, m.
    pub(super) spacing: f64,
    /// The zone before it where a stop is an end effect, m.
    pub(super) zone: f64,
    /// Whether `limits.duration` ended the run (else no crack for `limits.quiet_time`).
    pub(super) duration_ended: bool,
}

/// What the front did ([`Outcome`]), where it stopped, and how it moved on the way.
pub(super) fn outcome_figures(f: &mut Figures, front: &FrontFigures, origin: f64, end: &End) {
    let front_x = origin + front.reach;
    let end_distance = (end.last_breakable - front_x).max(0.0);
    let outcome = Outcome::of(end_distance, end.spacing, end.zone, end.duration_ended);
    f.text(
        "outcome",
        outcome.as_str(),
        "reached_end (the front reached the last breakable pore springs), end_effect (it stopped within end_zone of them), arrested (it stopped inside the model, away from the ends) or time_limit (still cracking when limits.duration ended: too short a run to tell)",
    )
    .key("outcome: {}");
    if outcome == Outcome::TimeLimit {
        f.text(
            "warning",
            "still cracking when limits.duration ended: lengthen it to see the outcome",
            "what a reader of the result must know",
        )
        .key("WARNING: {}");
    }
    let reached = matches!(outcome, Outcome::ReachedEnd | Outcome::EndEffect);
    f.yes_no(
        "reached_end",
        reached,
        "whether the front reached the end: the last breakable pore springs, or within end_zone of them (then end_effect is yes)",
    )
    .key("reached the end: {}");
    f.yes_no(
        "end_effect",
        outcome == Outcome::EndEffect,
        "whether the front stopped within end_zone of the last breakable pore springs, short of them: the end columns decided where",
    );
    f.yes_no(
        "arrested",
        outcome == Outcome::Arrested,
        "whether the front stopped (no crack for quiet_time) inside the model, away from the ends",
    );
    f.yes_no(
        "time_limit",
        outcome == Outcome::TimeLimit,
        "whether it was still cracking when limits.duration ended",
    );
    f.number(
        "front_reach_m",
        front.reach,
        "m",
        "the farthest advance from the incitation",
    );
    f.number(
        "front_x_m",
        front_x,
        "m",
        "where the front got to: x of its farthest advance",
    );
    f.number(
        "end_distance_m",
        end_distance,
        "m",
        "how far short of the last breakable pore springs before the end columns the front stopped",
    );
    f.number(
        "reached_within_m",
        REACHED_SPACINGS * end.spacing,
        "m",
        "a front this close to the last breakable pore springs reached the end",
    );
    f.number(
        "end_zone_m",
        end.zone,
        "m",
        "a stop this close to the last breakable pore springs is an end effect",
    );
    f.number(
        "arrest_x_m",
        if outcome == Outcome::Arrested {
            front_x
        } else {
            f64::NAN
        },
        "m",
        "where the front arrested (null unless it arrested)",
    )
    .key("arrested at x = {}");
    f.number(
        "last_advance_s",
        front.last_advance,
        "s",
        "time of the front's last advance after incitation",
    );
    f.count(
        "late_cracks",
        front.late,
        "cracks that broke well behind the front",
    );
    let speeds: Vec<f64> = front.segments.iter().map(|s| s.1).collect();
    f.count(
        "speed_alternations",
        alternations(&speeds),
        "how often the speed over 50 m windows crosses its median: the zigzag of 6.3.2.2",
    );
}
