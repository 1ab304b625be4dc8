//! A sphere on a tilted plane, the tilt applied by turning gravity: shared by the friction and the
//! rolling-resistance cases, which differ only in the world and in what they expect.

use uq_dem::{Vec3, World};

/// Gravity of magnitude `g` tilted by `phi` from the `-z` axis towards `+x`.
fn tilted(g: f64, phi: f64) -> Vec3 {
    Vec3::new(g * phi.sin(), 0.0, -g * phi.cos())
}

/// Tilt `w` to `theta` by turning gravity smoothly from vertical over 10 ms (about 100 periods
/// of the tangential spring), then hold the tilt 5 ms. A sudden tilt would load the undamped
/// tangential (or rolling) spring like a step and overshoot to twice the static demand, which is
/// the model's artefact, not the rigid-body problem.
pub fn tilt(w: &mut World, g: f64, theta: f64) {
    let ramp = 0.01;
    while w.time() < ramp {
        let tau = (w.time() / ramp).min(1.0);
        w.set_gravity(tilted(g, theta * tau * tau * (3.0 - 2.0 * tau)));
        w.step().expect("stable");
    }
    w.set_gravity(tilted(g, theta));
    w.step_n((0.005 / w.dt()) as u64).expect("stable");
}

/// Run `w` for `duration` and return the least-squares slope of sphere 0's `x` velocity against
/// time: its down-slope acceleration, with the residual spring oscillation averaged out.
pub fn fitted_acceleration(w: &mut World, duration: f64) -> f64 {
    let mut fit = LineFit::default();
    for _ in 0..(duration / w.dt()) as usize {
        w.step().expect("stable");
        fit.add(w.time(), w.velocities()[0].x);
    }
    fit.slope()
}

/// Least-squares line through `(t, v)` points, accumulated as they come.
#[derive(Default)]
pub struct LineFit {
    n: f64,
    st: f64,
    sv: f64,
    stt: f64,
    stv: f64,
}

impl LineFit {
    pub fn add(&mut self, t: f64, v: f64) {
        self.n += 1.0;
        self.st += t;
        self.sv += v;
        self.stt += t * t;
        self.stv += t * v;
    }

    pub fn slope(&self) -> f64 {
        (self.n * self.stv - self.st * self.sv) / (self.n * self.stt - self.st * self.st)
    }
}
