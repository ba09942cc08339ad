//! Exact Riemann solver for the one-dimensional Euler equations of an ideal gas.
//!
//! At `t = 0` two constant states `W_L = (rho_L, u_L, p_L)` and `W_R = (rho_R, u_R, p_R)` are
//! separated at `x = x0`; the gas obeys `p = (gamma - 1) rho e`. The solution is self-similar in
//! `S = (x - x0) / t` and consists of a left wave (shock or rarefaction), a contact
//! discontinuity moving with the star velocity `u*`, and a right wave. Pressure and velocity are
//! continuous across the contact; the density jumps from `rho*_L` to `rho*_R`.
//!
//! The star pressure is the root of the pressure function
//!
//! ```text
//! f(p) = f_L(p) + f_R(p) + (u_R - u_L),
//!
//! f_K(p) = (p - p_K) sqrt(A_K / (p + B_K))                          if p > p_K  (shock)
//!          2 c_K / (gamma - 1) ((p / p_K)^((gamma - 1) / (2 gamma)) - 1)  if p <= p_K (rarefaction)
//!
//! A_K = 2 / ((gamma + 1) rho_K),  B_K = (gamma - 1) / (gamma + 1) p_K,  c_K = sqrt(gamma p_K / rho_K),
//! ```
//!
//! which is monotone increasing and concave. It is found by a safeguarded Newton-Raphson
//! iteration started from the adaptive guess of Toro section 4.3.1 (primitive-variable,
//! two-rarefaction or two-shock approximation, kept positive), iterated until the relative
//! change of `p*` is below `1e-14`. Then `u* = (u_L + u_R) / 2 + (f_R(p*) - f_L(p*)) / 2`, and the
//! star densities follow from the Rankine-Hugoniot conditions (shock) or isentropic relations
//! (rarefaction). [`Solution::sample`] evaluates the complete solution at any `(x, t)`,
//! including inside rarefaction fans and for transonic (sonic) rarefactions, whose fan
//! straddles `x0`.
//!
//! If `u_R - u_L >= 2 (c_L + c_R) / (gamma - 1)` the pressure positivity condition (Toro
//! eq. 4.40) is violated: the rarefactions separate and leave a vacuum between them. This solver
//! does not construct vacuum solutions and returns [`RiemannError::Vacuum`] instead.
//!
//! # References
//!
//! - E. F. Toro (2009), *Riemann Solvers and Numerical Methods for Fluid Dynamics: A Practical
//!   Introduction*, 3rd ed., Springer, chapter 4 ("The Riemann Problem for the Euler
//!   Equations"): pressure function (sections 4.2-4.3), initial guesses (section 4.3.1),
//!   sampling of the solution (section 4.5), vacuum (section 4.6), test problems (Tables 4.1 and
//!   4.2).

use crate::types::Real;

/// Iteration stops when the relative change of the star pressure falls below this value.
const PRESSURE_TOLERANCE: Real = 1.0e-14;

/// Upper bound on Newton-Raphson iterations for the star pressure.
const MAX_ITERATIONS: usize = 100;

/// Pressure ratio below which the primitive-variable guess is used as it stands.
const PVRS_MAX_PRESSURE_RATIO: Real = 2.0;

/// Primitive state of an ideal gas.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Primitive {
    /// Mass density `rho`.
    pub density: Real,
    /// Velocity `u` along the axis.
    pub velocity: Real,
    /// Pressure `p`.
    pub pressure: Real,
}

impl Primitive {
    /// A state from density, velocity and pressure.
    pub const fn new(density: Real, velocity: Real, pressure: Real) -> Self {
        Self { density, velocity, pressure }
    }

    /// Sound speed `sqrt(gamma p / rho)` of an ideal gas with ratio of specific heats `gamma`.
    pub fn sound_speed(&self, gamma: Real) -> Real {
        (gamma * self.pressure / self.density).sqrt()
    }

    /// Specific internal energy `p / ((gamma - 1) rho)`.
    pub fn internal_energy(&self, gamma: Real) -> Real {
        self.pressure / ((gamma - 1.0) * self.density)
    }
}

/// A Riemann problem: left and right states separated at `x0` at t = 0, ratio of specific heats `gamma`.
#[derive(Clone, Copy, Debug)]
pub struct RiemannProblem {
    /// State for `x < x0` at `t = 0`.
    pub left: Primitive,
    /// State for `x > x0` at `t = 0`.
    pub right: Primitive,
    /// Ratio of specific heats; must exceed 1.
    pub gamma: Real,
    /// Position of the initial discontinuity.
    pub x0: Real,
}

/// The star region and wave structure.
#[derive(Clone, Copy, Debug)]
pub struct StarState {
    /// Pressure `p*`, common to both sides of the contact.
    pub pressure: Real,
    /// Velocity `u*`, common to both sides of the contact and equal to the contact speed.
    pub velocity: Real,
    /// Density `rho*_L` between the left wave and the contact.
    pub density_left: Real,
    /// Density `rho*_R` between the contact and the right wave.
    pub density_right: Real,
}

/// Which wave each side has, with its speeds (head/tail for a rarefaction, a single speed for a shock).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Wave {
    /// A shock travelling at `speed`.
    Shock {
        /// Shock speed.
        speed: Real,
    },
    /// A rarefaction fan bounded by its head (facing the undisturbed state) and its tail
    /// (facing the star region).
    Rarefaction {
        /// Speed of the head, `u_K -/+ c_K`.
        head: Real,
        /// Speed of the tail, `u* -/+ c*_K`.
        tail: Real,
    },
}

/// Why a Riemann problem could not be solved.
#[derive(Debug, thiserror::Error)]
pub enum RiemannError {
    /// The data violate the pressure positivity condition (Toro eq. 4.40): a vacuum forms.
    #[error(
        "vacuum is generated: u_R - u_L = {velocity_difference} is not below the critical value \
         2 (c_L + c_R) / (gamma - 1) = {critical} (pressure positivity condition, Toro 2009 \
         eq. 4.40), so the star pressure would not be positive"
    )]
    Vacuum {
        /// `u_R - u_L`.
        velocity_difference: Real,
        /// `2 (c_L + c_R) / (gamma - 1)`.
        critical: Real,
    },
    /// A density or pressure of an initial state is not positive and finite.
    #[error(
        "the {side} state has {quantity} = {value}; density and pressure must be positive and \
         finite"
    )]
    NonPositiveState {
        /// `"left"` or `"right"`.
        side: &'static str,
        /// `"density"` or `"pressure"`.
        quantity: &'static str,
        /// The offending value.
        value: Real,
    },
    /// A parameter other than density or pressure is out of range.
    #[error("invalid {name} = {value}: {requirement}")]
    InvalidParameter {
        /// Which parameter.
        name: &'static str,
        /// The offending value.
        value: Real,
        /// What the parameter must satisfy.
        requirement: &'static str,
    },
    /// The Newton-Raphson iteration for the star pressure did not converge.
    #[error(
        "the Newton-Raphson iteration for the star pressure did not converge in {iterations} \
         iterations (last pressure {pressure}, last relative change {relative_change})"
    )]
    NoConvergence {
        /// Iterations performed.
        iterations: usize,
        /// The last iterate.
        pressure: Real,
        /// The last relative change of the iterate.
        relative_change: Real,
    },
}

/// The solution of a [`RiemannProblem`]: star state and the two non-linear waves.
#[derive(Clone, Copy, Debug)]
pub struct Solution {
    problem: RiemannProblem,
    star: StarState,
    left_wave: Wave,
    right_wave: Wave,
}

/// Constants of the ideal-gas law that recur in the wave relations.
#[derive(Clone, Copy, Debug)]
struct Gas {
    gamma: Real,
    /// `(gamma - 1) / (2 gamma)`.
    z: Real,
    /// `(gamma + 1) / (2 gamma)`.
    shock_factor: Real,
    /// `(gamma - 1) / (gamma + 1)`.
    mu: Real,
}

impl Gas {
    fn new(gamma: Real) -> Self {
        Self {
            gamma,
            z: (gamma - 1.0) / (2.0 * gamma),
            shock_factor: (gamma + 1.0) / (2.0 * gamma),
            mu: (gamma - 1.0) / (gamma + 1.0),
        }
    }
}

/// One initial state with the derived quantities of its wave curve.
#[derive(Clone, Copy, Debug)]
struct SideState {
    state: Primitive,
    sound_speed: Real,
    /// `A_K = 2 / ((gamma + 1) rho_K)`.
    a: Real,
    /// `B_K = (gamma - 1) / (gamma + 1) p_K`.
    b: Real,
}

impl SideState {
    fn new(state: Primitive, gas: &Gas) -> Self {
        Self {
            state,
            sound_speed: state.sound_speed(gas.gamma),
            a: 2.0 / ((gas.gamma + 1.0) * state.density),
            b: gas.mu * state.pressure,
        }
    }

    /// `f_K(p)` and `f_K'(p)`: velocity change across the wave connecting this state to
    /// pressure `p`, and its derivative.
    fn pressure_function(&self, p: Real, gas: &Gas) -> (Real, Real) {
        let pk = self.state.pressure;
        if p > pk {
            let root = (self.a / (p + self.b)).sqrt();
            let value = (p - pk) * root;
            let derivative = root * (1.0 - 0.5 * (p - pk) / (p + self.b));
            (value, derivative)
        } else {
            let ratio = p / pk;
            let value = 2.0 * self.sound_speed / (gas.gamma - 1.0) * (ratio.powf(gas.z) - 1.0);
            let derivative = ratio.powf(-gas.shock_factor) / (self.state.density * self.sound_speed);
            (value, derivative)
        }
    }

    /// Density behind the wave where the pressure is `p_star`.
    fn star_density(&self, p_star: Real, gas: &Gas) -> Real {
        let ratio = p_star / self.state.pressure;
        if p_star > self.state.pressure {
            self.state.density * (ratio + gas.mu) / (gas.mu * ratio + 1.0)
        } else {
            self.state.density * ratio.powf(1.0 / gas.gamma)
        }
    }

    /// Sound speed behind a rarefaction ending at pressure `p_star`.
    fn star_sound_speed(&self, p_star: Real, gas: &Gas) -> Real {
        self.sound_speed * (p_star / self.state.pressure).powf(gas.z)
    }

    /// Mass flux `sqrt((p* + B_K) / A_K)` through a shock of strength `p_star`.
    fn shock_mass_flux(&self, p_star: Real) -> Real {
        ((p_star + self.b) / self.a).sqrt()
    }
}

fn check_state(state: &Primitive, side: &'static str) -> Result<(), RiemannError> {
    for (quantity, value) in [("density", state.density), ("pressure", state.pressure)] {
        if !(value.is_finite() && value > 0.0) {
            return Err(RiemannError::NonPositiveState { side, quantity, value });
        }
    }
    if !state.velocity.is_finite() {
        return Err(RiemannError::InvalidParameter {
            name: if side == "left" { "left velocity" } else { "right velocity" },
            value: state.velocity,
            requirement: "velocities must be finite",
        });
    }
    Ok(())
}

/// Adaptive initial guess for `p*` (Toro section 4.3.1), always positive when no vacuum forms.
fn initial_guess(left: &SideState, right: &SideState, gas: &Gas) -> Real {
    let (l, r) = (left.state, right.state);
    let du = r.velocity - l.velocity;
    let p_min = l.pressure.min(r.pressure);
    let p_max = l.pressure.max(r.pressure);

    let p_pvrs = 0.5 * (l.pressure + r.pressure)
        - 0.125 * du * (l.density + r.density) * (left.sound_speed + right.sound_speed);

    let two_rarefaction = || {
        let numerator = left.sound_speed + right.sound_speed - 0.5 * (gas.gamma - 1.0) * du;
        let denominator =
            left.sound_speed / l.pressure.powf(gas.z) + right.sound_speed / r.pressure.powf(gas.z);
        (numerator / denominator).powf(1.0 / gas.z)
    };

    let guess = if p_max / p_min <= PVRS_MAX_PRESSURE_RATIO && p_pvrs >= p_min && p_pvrs <= p_max {
        p_pvrs
    } else if p_pvrs < p_min {
        two_rarefaction()
    } else {
        let p0 = p_pvrs.max(0.0);
        let gl = (left.a / (p0 + left.b)).sqrt();
        let gr = (right.a / (p0 + right.b)).sqrt();
        (gl * l.pressure + gr * r.pressure - du) / (gl + gr)
    };

    if guess.is_finite() && guess > 0.0 {
        guess
    } else {
        two_rarefaction()
    }
}

/// Root of the pressure function by Newton-Raphson, safeguarded by the bracket that the signs
/// of `f` provide (`f(0) < 0` when no vacuum forms, `f` increasing).
fn star_pressure(left: &SideState, right: &SideState, gas: &Gas) -> Result<Real, RiemannError> {
    let du = right.state.velocity - left.state.velocity;
    let mut p = initial_guess(left, right, gas);
    let mut lower: Real = 0.0;
    let mut upper = Real::INFINITY;
    let mut change = Real::INFINITY;

    for _ in 0..MAX_ITERATIONS {
        let (fl, dfl) = left.pressure_function(p, gas);
        let (fr, dfr) = right.pressure_function(p, gas);
        let f = fl + fr + du;
        if f == 0.0 {
            return Ok(p);
        }
        if f < 0.0 {
            lower = p;
        } else {
            upper = p;
        }

        let newton = p - f / (dfl + dfr);
        let next = if newton > 0.0 && newton >= lower && newton <= upper {
            newton
        } else if upper.is_finite() {
            0.5 * (lower + upper)
        } else {
            2.0 * p
        };

        change = 2.0 * (next - p).abs() / (next + p);
        p = next;
        let bracket_collapsed = upper.is_finite() && upper - lower <= PRESSURE_TOLERANCE * upper;
        if change < PRESSURE_TOLERANCE || bracket_collapsed {
            return Ok(p);
        }
    }

    Err(RiemannError::NoConvergence { iterations: MAX_ITERATIONS, pressure: p, relative_change: change })
}

impl RiemannProblem {
    /// A Riemann problem from its two states, ratio of specific heats and initial
    /// discontinuity position.
    pub const fn new(left: Primitive, right: Primitive, gamma: Real, x0: Real) -> Self {
        Self { left, right, gamma, x0 }
    }

    /// Sod's shock tube: `(1, 0, 1) | (0.125, 0, 0.1)`, `gamma = 1.4`, `x0 = 0.5`.
    pub const fn sod() -> Self {
        Self::new(Primitive::new(1.0, 0.0, 1.0), Primitive::new(0.125, 0.0, 0.1), 1.4, 0.5)
    }

    /// Solves the problem exactly.
    ///
    /// Fails with [`RiemannError::NonPositiveState`] or [`RiemannError::InvalidParameter`] on
    /// invalid data, [`RiemannError::Vacuum`] when the pressure positivity condition is
    /// violated, and [`RiemannError::NoConvergence`] if the star pressure iteration stalls.
    pub fn solve(&self) -> Result<Solution, RiemannError> {
        if !(self.gamma.is_finite() && self.gamma > 1.0) {
            return Err(RiemannError::InvalidParameter {
                name: "gamma",
                value: self.gamma,
                requirement: "the ratio of specific heats must be finite and greater than 1",
            });
        }
        if !self.x0.is_finite() {
            return Err(RiemannError::InvalidParameter {
                name: "x0",
                value: self.x0,
                requirement: "the discontinuity position must be finite",
            });
        }
        check_state(&self.left, "left")?;
        check_state(&self.right, "right")?;

        let gas = Gas::new(self.gamma);
        let left = SideState::new(self.left, &gas);
        let right = SideState::new(self.right, &gas);

        let velocity_difference = self.right.velocity - self.left.velocity;
        let critical = 2.0 * (left.sound_speed + right.sound_speed) / (self.gamma - 1.0);
        if velocity_difference >= critical {
            return Err(RiemannError::Vacuum { velocity_difference, critical });
        }

        let p_star = star_pressure(&left, &right, &gas)?;
        let (fl, _) = left.pressure_function(p_star, &gas);
        let (fr, _) = right.pressure_function(p_star, &gas);
        let u_star = 0.5 * (self.left.velocity + self.right.velocity) + 0.5 * (fr - fl);

        let star = StarState {
            pressure: p_star,
            velocity: u_star,
            density_left: left.star_density(p_star, &gas),
            density_right: right.star_density(p_star, &gas),
        };

        let left_wave = if p_star > self.left.pressure {
            Wave::Shock { speed: self.left.velocity - left.shock_mass_flux(p_star) / self.left.density }
        } else {
            Wave::Rarefaction {
                head: self.left.velocity - left.sound_speed,
                tail: u_star - left.star_sound_speed(p_star, &gas),
            }
        };
        let right_wave = if p_star > self.right.pressure {
            Wave::Shock { speed: self.right.velocity + right.shock_mass_flux(p_star) / self.right.density }
        } else {
            Wave::Rarefaction {
                head: self.right.velocity + right.sound_speed,
                tail: u_star + right.star_sound_speed(p_star, &gas),
            }
        };

        Ok(Solution { problem: *self, star, left_wave, right_wave })
    }
}

impl Solution {
    /// The problem that was solved.
    pub fn problem(&self) -> RiemannProblem {
        self.problem
    }

    /// The star-region state.
    pub fn star(&self) -> StarState {
        self.star
    }

    /// The wave separating the left state from the star region.
    pub fn left_wave(&self) -> Wave {
        self.left_wave
    }

    /// The wave separating the star region from the right state.
    pub fn right_wave(&self) -> Wave {
        self.right_wave
    }

    /// Speed of the contact discontinuity, equal to `u*`.
    pub fn contact_speed(&self) -> Real {
        self.star.velocity
    }

    /// Sample at position x and time t > 0 (t == 0 returns the initial states).
    ///
    /// For `t <= 0` the initial data are returned: the left state for `x < x0`, the right
    /// state otherwise.
    pub fn sample(&self, x: Real, t: Real) -> Primitive {
        let problem = &self.problem;
        if t <= 0.0 {
            return if x < problem.x0 { problem.left } else { problem.right };
        }
        let s = (x - problem.x0) / t;
        if s <= self.star.velocity {
            self.sample_left(s)
        } else {
            self.sample_right(s)
        }
    }

    /// Specific internal energy p / ((gamma - 1) rho) at (x, t).
    pub fn internal_energy(&self, x: Real, t: Real) -> Real {
        self.sample(x, t).internal_energy(self.problem.gamma)
    }

    /// The solution left of the contact at similarity coordinate `s = (x - x0) / t`.
    fn sample_left(&self, s: Real) -> Primitive {
        let left = self.problem.left;
        let star = Primitive::new(self.star.density_left, self.star.velocity, self.star.pressure);
        match self.left_wave {
            Wave::Shock { speed } => {
                if s < speed {
                    left
                } else {
                    star
                }
            }
            Wave::Rarefaction { head, tail } => {
                if s <= head {
                    left
                } else if s >= tail {
                    star
                } else {
                    let gamma = self.problem.gamma;
                    let c = left.sound_speed(gamma);
                    let g1 = gamma - 1.0;
                    let g2 = gamma + 1.0;
                    let base = 2.0 / g2 + g1 / (g2 * c) * (left.velocity - s);
                    Primitive::new(
                        left.density * base.powf(2.0 / g1),
                        2.0 / g2 * (c + 0.5 * g1 * left.velocity + s),
                        left.pressure * base.powf(2.0 * gamma / g1),
                    )
                }
            }
        }
    }

    /// The solution right of the contact at similarity coordinate `s = (x - x0) / t`.
    fn sample_right(&self, s: Real) -> Primitive {
        let right = self.problem.right;
        let star = Primitive::new(self.star.density_right, self.star.velocity, self.star.pressure);
        match self.right_wave {
            Wave::Shock { speed } => {
                if s > speed {
                    right
                } else {
                    star
                }
            }
            Wave::Rarefaction { head, tail } => {
                if s >= head {
                    right
                } else if s <= tail {
                    star
                } else {
                    let gamma = self.problem.gamma;
                    let c = right.sound_speed(gamma);
                    let g1 = gamma - 1.0;
                    let g2 = gamma + 1.0;
                    let base = 2.0 / g2 - g1 / (g2 * c) * (right.velocity - s);
                    Primitive::new(
                        right.density * base.powf(2.0 / g1),
                        2.0 / g2 * (-c + 0.5 * g1 * right.velocity + s),
                        right.pressure * base.powf(2.0 * gamma / g1),
                    )
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const T: Real = 0.2;

    fn relative_error(value: Real, reference: Real) -> Real {
        ((value - reference) / reference).abs()
    }

    fn assert_close(value: Real, reference: Real, tolerance: Real, what: &str) {
        assert!(
            (value - reference).abs() <= tolerance,
            "{what}: got {value:.12}, expected {reference:.12} (tolerance {tolerance:e})"
        );
    }

    fn assert_relative(value: Real, reference: Real, tolerance: Real, what: &str) {
        assert!(
            relative_error(value, reference) <= tolerance,
            "{what}: got {value:.12}, expected {reference:.12} (relative tolerance {tolerance:e})"
        );
    }

    fn solve(problem: &RiemannProblem) -> Solution {
        match problem.solve() {
            Ok(solution) => solution,
            Err(error) => panic!("solver failed: {error}"),
        }
    }

    fn toro(left: (Real, Real, Real), right: (Real, Real, Real)) -> RiemannProblem {
        RiemannProblem::new(
            Primitive::new(left.0, left.1, left.2),
            Primitive::new(right.0, right.1, right.2),
            1.4,
            0.5,
        )
    }

    /// Positions at time `t` where the solution is not smooth: wave fronts and the contact.
    fn breakpoints(solution: &Solution, t: Real) -> Vec<Real> {
        let x0 = solution.problem().x0;
        let mut speeds = vec![solution.contact_speed()];
        for wave in [solution.left_wave(), solution.right_wave()] {
            match wave {
                Wave::Shock { speed } => speeds.push(speed),
                Wave::Rarefaction { head, tail } => speeds.extend([head, tail]),
            }
        }
        speeds.into_iter().map(|s| x0 + s * t).collect()
    }

    /// Composite Simpson quadrature of `g(state)` over `[a, b]`, split at the wave positions.
    fn integrate(solution: &Solution, t: Real, a: Real, b: Real, g: impl Fn(&Primitive) -> Real) -> Real {
        let mut nodes = vec![a, b];
        nodes.extend(breakpoints(solution, t).into_iter().filter(|&x| x > a && x < b));
        nodes.sort_by(|p, q| p.total_cmp(q));
        let panels = 2000;
        let mut total = 0.0;
        for segment in nodes.windows(2) {
            let (lo, hi) = (segment[0], segment[1]);
            let h = (hi - lo) / panels as Real;
            // Evaluate slightly inside the segment ends so each end takes its own side's state.
            let eval = |x: Real| {
                let nudge = 1e-12 * (hi - lo);
                g(&solution.sample(x.clamp(lo + nudge, hi - nudge), t))
            };
            let mut sum = eval(lo) + eval(hi);
            for i in 1..panels {
                let weight = if i % 2 == 1 { 4.0 } else { 2.0 };
                sum += weight * eval(lo + i as Real * h);
            }
            total += sum * h / 3.0;
        }
        total
    }

    #[test]
    fn sod_star_state() {
        let solution = solve(&RiemannProblem::sod());
        let star = solution.star();
        assert_relative(star.pressure, 0.3031301781, 1e-9, "p*");
        assert_relative(star.velocity, 0.9274526200, 1e-9, "u*");
        assert_relative(star.density_left, 0.4263194282, 1e-9, "rho*_L");
        assert_relative(star.density_right, 0.2655737117, 1e-9, "rho*_R");
        assert_eq!(solution.contact_speed(), star.velocity);
    }

    #[test]
    fn sod_wave_positions() {
        let solution = solve(&RiemannProblem::sod());
        let x0 = solution.problem().x0;
        match solution.left_wave() {
            Wave::Rarefaction { head, tail } => {
                assert_close(x0 + head * T, 0.2633568, 1e-6, "rarefaction head");
                assert_close(x0 + tail * T, 0.4859454, 1e-6, "rarefaction tail");
            }
            wave => panic!("expected a left rarefaction, got {wave:?}"),
        }
        assert_close(x0 + solution.contact_speed() * T, 0.6854905, 1e-6, "contact");
        match solution.right_wave() {
            Wave::Shock { speed } => assert_close(x0 + speed * T, 0.8504312, 1e-6, "shock"),
            wave => panic!("expected a right shock, got {wave:?}"),
        }
    }

    #[test]
    fn sod_samples() {
        let solution = solve(&RiemannProblem::sod());
        for (x, rho, u, p) in [(0.30, 0.877453, 0.152680, 0.832747), (0.40, 0.602938, 0.569347, 0.492472)] {
            let state = solution.sample(x, T);
            assert_close(state.density, rho, 1e-6, "density");
            assert_close(state.velocity, u, 1e-6, "velocity");
            assert_close(state.pressure, p, 1e-6, "pressure");
        }
        let star = solution.star();
        let left_star = solution.sample(0.6, T);
        assert_eq!(left_star.density, star.density_left);
        let right_star = solution.sample(0.8, T);
        assert_eq!(right_star.density, star.density_right);
        assert_eq!(solution.sample(0.1, T), RiemannProblem::sod().left);
        assert_eq!(solution.sample(0.9, T), RiemannProblem::sod().right);
        assert_relative(solution.internal_energy(0.9, T), 0.1 / (0.4 * 0.125), 1e-15, "internal energy");
    }

    #[test]
    fn sod_initial_time_returns_initial_states() {
        let problem = RiemannProblem::sod();
        let solution = solve(&problem);
        assert_eq!(solution.sample(0.49, 0.0), problem.left);
        assert_eq!(solution.sample(0.51, 0.0), problem.right);
    }

    #[test]
    fn sod_conserved_integrals() {
        let solution = solve(&RiemannProblem::sod());
        let gamma = solution.problem().gamma;
        let mass = integrate(&solution, T, 0.0, 1.0, |w| w.density);
        let momentum = integrate(&solution, T, 0.0, 1.0, |w| w.density * w.velocity);
        let energy = integrate(&solution, T, 0.0, 1.0, |w| {
            w.density * (w.internal_energy(gamma) + 0.5 * w.velocity * w.velocity)
        });
        assert_close(mass, 0.5625, 1e-6, "mass");
        assert_close(momentum, 0.18, 1e-6, "momentum");
        assert_close(energy, 1.375, 1e-6, "total energy");
    }

    #[test]
    fn toro_test_2_two_rarefactions() {
        let solution = solve(&toro((1.0, -2.0, 0.4), (1.0, 2.0, 0.4)));
        let star = solution.star();
        assert_close(star.pressure, 0.00189, 5e-6, "p*");
        assert_close(star.velocity, 0.0, 1e-12, "u*");
        assert!(matches!(solution.left_wave(), Wave::Rarefaction { .. }));
        assert!(matches!(solution.right_wave(), Wave::Rarefaction { .. }));
        assert_relative(star.density_left, star.density_right, 1e-12, "symmetry");
        assert_close(star.density_left, 0.02185, 5e-6, "rho*");
    }

    #[test]
    fn toro_test_3_strong_shock() {
        let solution = solve(&toro((1.0, 0.0, 1000.0), (1.0, 0.0, 0.01)));
        let star = solution.star();
        assert_relative(star.pressure, 460.894, 5e-6, "p*");
        assert_relative(star.velocity, 19.5975, 5e-6, "u*");
        assert_relative(star.density_left, 0.57506, 5e-6, "rho*_L");
        assert_relative(star.density_right, 5.99924, 5e-6, "rho*_R");
        assert!(matches!(solution.left_wave(), Wave::Rarefaction { .. }));
        assert!(matches!(solution.right_wave(), Wave::Shock { .. }));
    }

    #[test]
    fn toro_test_5_colliding_shocks() {
        let solution = solve(&toro((5.99924, 19.5975, 460.894), (5.99242, -6.19633, 46.0950)));
        let star = solution.star();
        assert_relative(star.pressure, 1691.64, 5e-6, "p*");
        assert_relative(star.velocity, 8.68975, 5e-6, "u*");
        assert_relative(star.density_left, 14.2823, 5e-6, "rho*_L");
        assert_relative(star.density_right, 31.0426, 5e-6, "rho*_R");
        assert!(matches!(solution.left_wave(), Wave::Shock { .. }));
        assert!(matches!(solution.right_wave(), Wave::Shock { .. }));
    }

    #[test]
    fn toro_test_4_left_shock() {
        let solution = solve(&toro((1.0, 0.0, 0.01), (1.0, 0.0, 100.0)));
        let star = solution.star();
        assert_relative(star.pressure, 46.0950, 5e-6, "p*");
        assert_relative(star.velocity, -6.19633, 5e-6, "u*");
        assert!(matches!(solution.left_wave(), Wave::Shock { .. }));
        assert!(matches!(solution.right_wave(), Wave::Rarefaction { .. }));
    }

    #[test]
    fn star_pressure_is_a_root_of_the_pressure_function() {
        let problems = [
            RiemannProblem::sod(),
            toro((1.0, -2.0, 0.4), (1.0, 2.0, 0.4)),
            toro((1.0, 0.0, 1000.0), (1.0, 0.0, 0.01)),
            toro((1.0, 0.0, 0.01), (1.0, 0.0, 100.0)),
            toro((5.99924, 19.5975, 460.894), (5.99242, -6.19633, 46.0950)),
            toro((1.0, 0.75, 1.0), (0.125, 0.0, 0.1)),
            toro((1.0, -5.0, 1.0), (1.0, 5.0, 1.0)),
            toro((1.0, 30.0, 1.0), (1.0, -30.0, 1.0)),
        ];
        for problem in problems {
            let solution = solve(&problem);
            let gas = Gas::new(problem.gamma);
            let left = SideState::new(problem.left, &gas);
            let right = SideState::new(problem.right, &gas);
            let p = solution.star().pressure;
            let (fl, dfl) = left.pressure_function(p, &gas);
            let (fr, dfr) = right.pressure_function(p, &gas);
            let residual = fl + fr + problem.right.velocity - problem.left.velocity;
            let scale = fl.abs() + fr.abs() + problem.left.velocity.abs() + problem.right.velocity.abs();
            assert!(residual.abs() <= 1e-13 * scale, "{problem:?}: f(p*) = {residual:e}");
            assert!((residual / (dfl + dfr)).abs() <= 1e-13 * p, "{problem:?}");
            let ul = problem.left.velocity - fl;
            let ur = problem.right.velocity + fr;
            assert_close(ul, solution.star().velocity, 1e-12 * (1.0 + ul.abs()), "u* from left");
            assert_close(ur, solution.star().velocity, 1e-12 * (1.0 + ur.abs()), "u* from right");
        }
    }

    #[test]
    fn mirrored_sod_has_left_shock_and_right_rarefaction() {
        let sod = solve(&RiemannProblem::sod());
        let mirrored_problem =
            RiemannProblem::new(RiemannProblem::sod().right, RiemannProblem::sod().left, 1.4, 0.5);
        let mirrored = solve(&mirrored_problem);
        assert_relative(mirrored.star().pressure, sod.star().pressure, 1e-13, "p* mirrored");
        assert_relative(mirrored.star().velocity, -sod.star().velocity, 1e-13, "u* mirrored");
        assert!(matches!(mirrored.left_wave(), Wave::Shock { .. }));
        assert!(matches!(mirrored.right_wave(), Wave::Rarefaction { .. }));
        for x in [0.1, 0.16, 0.25, 0.4, 0.55, 0.6, 0.65, 0.7, 0.8, 0.9] {
            let a = sod.sample(x, T);
            let b = mirrored.sample(1.0 - x, T);
            assert_close(b.density, a.density, 1e-12, "mirrored density");
            assert_close(b.velocity, -a.velocity, 1e-12, "mirrored velocity");
            assert_close(b.pressure, a.pressure, 1e-12, "mirrored pressure");
        }
    }

    #[test]
    fn sonic_rarefaction_is_sampled_inside_the_fan() {
        // Toro's modified Sod problem: the left rarefaction straddles x0.
        let solution = solve(&toro((1.0, 0.75, 1.0), (0.125, 0.0, 0.1)));
        match solution.left_wave() {
            Wave::Rarefaction { head, tail } => assert!(head < 0.0 && tail > 0.0),
            wave => panic!("expected a left rarefaction, got {wave:?}"),
        }
        let at_x0 = solution.sample(0.5, T);
        let c = at_x0.sound_speed(1.4);
        assert_relative(at_x0.velocity, c, 1e-12, "sonic point u = c");
        let gamma = 1.4;
        let entropy = |w: &Primitive| w.pressure / w.density.powf(gamma);
        assert_relative(entropy(&at_x0), entropy(&solution.problem().left), 1e-12, "isentropic fan");
    }

    #[test]
    fn galilean_invariance() {
        let shift = 0.37;
        let base = RiemannProblem::sod();
        let mut moved = base;
        moved.left.velocity += shift;
        moved.right.velocity += shift;
        let a = solve(&base);
        let b = solve(&moved);
        assert_relative(b.star().pressure, a.star().pressure, 1e-12, "p*");
        assert_close(b.star().velocity, a.star().velocity + shift, 1e-12, "u*");
        assert_relative(b.star().density_left, a.star().density_left, 1e-12, "rho*_L");
        assert_relative(b.star().density_right, a.star().density_right, 1e-12, "rho*_R");
        for x in [0.1, 0.27, 0.3, 0.4, 0.48, 0.6, 0.7, 0.84, 0.9] {
            let wa = a.sample(x, T);
            let wb = b.sample(x + shift * T, T);
            assert_close(wb.density, wa.density, 1e-12, "density");
            assert_close(wb.velocity, wa.velocity + shift, 1e-12, "velocity");
            assert_close(wb.pressure, wa.pressure, 1e-12, "pressure");
        }
    }

    #[test]
    fn vacuum_generation_is_an_error() {
        let problem = toro((1.0, -20.0, 1.0), (1.0, 20.0, 1.0));
        match problem.solve() {
            Err(error @ RiemannError::Vacuum { .. }) => {
                assert!(error.to_string().contains("vacuum"));
            }
            other => panic!("expected a vacuum error, got {other:?}"),
        }
    }

    #[test]
    fn invalid_states_are_errors() {
        let mut problem = RiemannProblem::sod();
        problem.right.density = 0.0;
        assert!(matches!(
            problem.solve(),
            Err(RiemannError::NonPositiveState { side: "right", quantity: "density", .. })
        ));
        let mut problem = RiemannProblem::sod();
        problem.left.pressure = -1.0;
        assert!(matches!(
            problem.solve(),
            Err(RiemannError::NonPositiveState { side: "left", quantity: "pressure", .. })
        ));
        let mut problem = RiemannProblem::sod();
        problem.gamma = 1.0;
        assert!(matches!(problem.solve(), Err(RiemannError::InvalidParameter { name: "gamma", .. })));
        let mut problem = RiemannProblem::sod();
        problem.left.velocity = Real::NAN;
        assert!(matches!(problem.solve(), Err(RiemannError::InvalidParameter { .. })));
    }
}
