//! The immutable description of a cable robot (Pinocchio's "Model"): m >= 6
//! cables on one 6-DOF platform, each with its own anchor, platform
//! attachment, axial stiffness, weight and tension limits; the platform's
//! mass and the environment. It is `Send + Sync` and derived state free;
//! per-thread scratch state lives in [`crate::Data`].

use nalgebra::{Matrix3, Vector3, Vector6};

use crate::catenary::Cable;
use crate::error::{finite, positive, CableError, Result};
use crate::pose::Pose;

/// The number of cables of the FAST models, and the fewest any model has
/// (one per degree of freedom of the platform).
pub const MIN_CABLES: usize = 6;

/// Geometry beyond 1000 km is no cable robot (and its forces leave floating point).
pub(crate) const MAX_COORDINATE_M: f64 = 1e6;

/// One cable of a robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CableSpec {
    /// Where the cable leaves the frame, B_i (m), inertial frame.
    pub anchor: Vector3<f64>,
    /// Where it holds the platform, a_i (m), platform frame.
    pub attachment: Vector3<f64>,
    /// Axial stiffness EA0 and weight per unstrained metre w.
    pub cable: Cable,
    /// Lowest admissible tension anywhere along the cable (N), >= 0.
    pub tension_min: f64,
    /// Highest admissible tension anywhere along the cable (N); infinity for no limit.
    pub tension_max: f64,
    /// Radius of the pulley at the anchor (m); 0 for a fixed exit point.
    /// With a pulley, `anchor` is the pulley's entry point P (see [`crate::pulley`]).
    pub pulley_radius: f64,
    /// Axial internal damping BA (N s): a segment's tension is
    /// `EA0 eps + BA d(eps)/dt` in the dynamic models; 0 for none.
    pub damping: f64,
}

impl CableSpec {
    /// A cable from `anchor` (inertial frame) to `attachment` (platform
    /// frame) with no tension limits beyond tautness.
    #[must_use]
    pub fn new(anchor: [f64; 3], attachment: [f64; 3], cable: Cable) -> Self {
        Self {
            anchor: Vector3::from(anchor),
            attachment: Vector3::from(attachment),
            cable,
            tension_min: 0.0,
            tension_max: f64::INFINITY,
            pulley_radius: 0.0,
            damping: 0.0,
        }
    }

    /// The same cable with axial damping `damping` BA (N s).
    #[must_use]
    pub fn with_damping(self, damping: f64) -> Self {
        Self { damping, ..self }
    }

    /// The same cable over a pulley of radius `radius_m` at its anchor.
    #[must_use]
    pub fn with_pulley(self, radius_m: f64) -> Self {
        Self {
            pulley_radius: radius_m,
            ..self
        }
    }

    /// The same cable with tension limits `[tension_min, tension_max]` (N).
    #[must_use]
    pub fn with_limits(self, tension_min: f64, tension_max: f64) -> Self {
        Self {
            tension_min,
            tension_max,
            ..self
        }
    }

    /// Whether the limits say more than "taut".
    #[must_use]
    pub fn has_limits(&self) -> bool {
        self.tension_min > 0.0 || self.tension_max < f64::INFINITY
    }
}

/// A cable-driven parallel robot holding one rigid platform.
#[derive(Debug, Clone, PartialEq)]
pub struct Manipulator {
    cables: Vec<CableSpec>,
    mass: f64,
    /// The platform's inertia about its centre of mass in platform axes
    /// (kg m^2), symmetric positive definite; `None`: no dynamics.
    inertia: Option<Matrix3<f64>>,
    gravity: f64,
    home: Pose,
    ground: f64,
    platform_scale: f64,
    /// A wrench applied to the platform besides its weight (force at O',
    /// N; moment about O', N m; inertial frame): zero, except in the
    /// loaded copies that wrench feasibility makes.
    external: Vector6<f64>,
    /// The wrench the cables must supply (the weight, less `external`) and
    /// the force scale of statics residuals, fixed with the fields above.
    required: Vector6<f64>,
    force_scale: f64,
}

impl Manipulator {
    /// A robot from its cables, listed in order.
    ///
    /// * `cables`: at least [`MIN_CABLES`]; anchors pairwise distinct.
    /// * `mass`: platform mass (kg); `gravity`: g (m/s^2).
    /// * `home`: the pose FK starts from when given no guess.
    ///
    /// # Errors
    /// [`CableError::InvalidInput`] naming the first unusable field.
    pub fn new(cables: Vec<CableSpec>, mass: f64, gravity: f64, home: Pose) -> Result<Self> {
        if cables.len() < MIN_CABLES {
            return Err(CableError::InvalidInput {
                name: "cables",
                value: cables.len() as f64,
                reason: "a 6-DOF platform needs at least 6 cables",
            });
        }
        let mut checked = Vec::with_capacity(cables.len());
        for (i, c) in cables.iter().enumerate() {
            for (name, p) in [("anchors", &c.anchor), ("attachments", &c.attachment)] {
                for &v in p.iter() {
                    finite(name, v)?;
                    if v.abs() > MAX_COORDINATE_M {
                        return Err(CableError::InvalidInput {
                            name,
                            value: v,
                            reason: "coordinates must be within +-1e6 m",
                        });
                    }
                }
            }
            if cables[..i].iter().any(|o| o.anchor == c.anchor) {
                return Err(CableError::InvalidInput {
                    name: "anchors",
                    value: c.anchor.x,
                    reason: "two anchor points coincide",
                });
            }
            let lo = c.tension_min;
            if !(lo.is_finite() && lo >= 0.0) {
                return Err(CableError::InvalidInput {
                    name: "tension_min",
                    value: lo,
                    reason: "must be finite and >= 0",
                });
            }
            if c.tension_max.is_nan() || c.tension_max <= lo {
                return Err(CableError::InvalidInput {
                    name: "tension_max",
                    value: c.tension_max,
                    reason: "must exceed tension_min (infinity for no limit)",
                });
            }
            if !(c.damping.is_finite() && c.damping >= 0.0) {
                return Err(CableError::InvalidInput {
                    name: "damping",
                    value: c.damping,
                    reason: "axial damping must be finite and >= 0",
                });
            }
            let r = c.pulley_radius;
            if !(r.is_finite() && (0.0..=1e3).contains(&r)) {
                return Err(CableError::InvalidInput {
                    name: "pulley_radius",
                    value: r,
                    reason: "must be finite, >= 0 and at most 1 km",
                });
            }
            checked.push(CableSpec {
                cable: Cable::new(c.cable.ea, c.cable.w)?,
                ..*c
            });
        }
        for v in home {
            finite("home", v)?;
        }
        Ok(Self {
            platform_scale: platform_scale(&checked),
            cables: checked,
            mass: positive("mass", mass)?,
            inertia: None,
            gravity: positive("gravity", gravity)?,
            home,
            ground: f64::NEG_INFINITY,
            external: Vector6::zeros(),
            required: Vector6::zeros(),
            force_scale: 0.0,
        }
        .with_statics())
    }

    /// The cables, in order.
    #[must_use]
    pub fn cables(&self) -> &[CableSpec] {
        &self.cables
    }
    /// The number of cables m.
    #[must_use]
    pub fn n_cables(&self) -> usize {
        self.cables.len()
    }
    /// Platform mass (kg).
    #[must_use]
    pub fn mass(&self) -> f64 {
        self.mass
    }
    /// The platform's inertia about its centre of mass in platform axes
    /// (kg m^2); `None` for a model without dynamics.
    #[must_use]
    pub fn inertia(&self) -> Option<&Matrix3<f64>> {
        self.inertia.as_ref()
    }

    /// The same manipulator with the platform inertia `inertia` (kg m^2,
    /// about the centre of mass, platform axes).
    ///
    /// # Errors
    /// [`CableError::InvalidInput`] naming `inertia` unless it is finite,
    /// symmetric (to 1e-9 of its largest entry) and positive definite.
    pub fn with_inertia(mut self, inertia: Matrix3<f64>) -> Result<Self> {
        let scale = inertia.amax();
        let bad = |reason| {
            Err(CableError::InvalidInput {
                name: "inertia",
                value: scale,
                reason,
            })
        };
        if !inertia.iter().all(|v| v.is_finite()) {
            return bad("must be finite");
        }
        if (inertia - inertia.transpose()).amax() > 1e-9 * scale {
            return bad("must be symmetric");
        }
        let sym = (inertia + inertia.transpose()) * 0.5;
        if scale <= 0.0 || sym.cholesky().is_none() {
            return bad("must be positive definite");
        }
        self.inertia = Some(sym);
        Ok(self)
    }

    /// Gravity (m/s^2).
    #[must_use]
    pub fn gravity(&self) -> f64 {
        self.gravity
    }
    /// Platform weight m g (N).
    #[must_use]
    pub fn weight(&self) -> f64 {
        self.mass * self.gravity
    }
    /// FK's default starting pose.
    #[must_use]
    pub fn home(&self) -> &Pose {
        &self.home
    }
    /// Height of the ground (m): IK refuses poses whose cables would sag
    /// below it. Minus infinity (no ground) unless set with [`Manipulator::with_ground`].
    #[must_use]
    pub fn ground(&self) -> f64 {
        self.ground
    }
    /// Whether any cable runs over a pulley.
    #[must_use]
    pub fn has_pulleys(&self) -> bool {
        self.cables.iter().any(|c| c.pulley_radius > 0.0)
    }

    /// Whether any cable has limits beyond tautness.
    #[must_use]
    pub fn has_limits(&self) -> bool {
        self.cables.iter().any(CableSpec::has_limits)
    }

    /// The same manipulator with every cable's upper tension limit `k`
    /// times its own (`k` > 1: a wider band, for a start of the margin's
    /// steps).
    pub(crate) fn with_tension_max_scaled(&self, k: f64) -> Self {
        let mut wider = self.clone();
        for c in &mut wider.cables {
            c.tension_max *= k;
        }
        wider
    }

    /// The same manipulator with the ground at height `ground` (m); minus
    /// infinity for none.
    ///
    /// # Errors
    /// [`CableError::InvalidInput`] for NaN or plus infinity.
    pub fn with_ground(mut self, ground: f64) -> Result<Self> {
        if ground.is_nan() || ground == f64::INFINITY {
            return Err(CableError::InvalidInput {
                name: "ground",
                value: ground,
                reason: "must be a height or minus infinity",
            });
        }
        self.ground = ground;
        Ok(self)
    }

    /// The wrench applied to the platform besides its weight (N, N m about O').
    #[must_use]
    pub fn external_wrench(&self) -> &Vector6<f64> {
        &self.external
    }

    /// The same manipulator with `wrench` (force at O', N; moment about O',
    /// N m; inertial frame) applied to the platform besides its weight:
    /// the load of [`crate::feasibility`]. IK balances it; FK does not
    /// take it (its energy holds the weight only), so it is not public.
    ///
    /// # Errors
    /// [`CableError::InvalidInput`] for a non-finite component.
    pub(crate) fn loaded(&self, wrench: &Vector6<f64>) -> Result<Self> {
        for &v in wrench.iter() {
            finite("wrench", v)?;
        }
        let mut out = self.clone();
        out.external = *wrench;
        Ok(out.with_statics())
    }

    /// Fixes the wrench the cables must supply and the residuals' force
    /// scale: the weight, or the external wrench's force (or moment over
    /// the platform's scale) where larger.
    fn with_statics(mut self) -> Self {
        let weight = self.mass * self.gravity;
        self.required = Vector6::new(0.0, 0.0, weight, 0.0, 0.0, 0.0) - self.external;
        self.force_scale = weight
            .max(self.external.fixed_rows::<3>(0).norm())
            .max(self.external.fixed_rows::<3>(3).norm() / self.platform_scale);
        self
    }

    /// The wrench the cables must supply at O' (N, N m): the weight,
    /// upwards, less the external wrench.
    #[must_use]
    pub fn required_wrench(&self) -> &Vector6<f64> {
        &self.required
    }

    /// The force scale of statics residuals (N).
    #[must_use]
    pub fn force_scale(&self) -> f64 {
        self.force_scale
    }

    /// A length scale of the platform for scaling moments (m): the largest
    /// distance of an attachment from O' (at least 1 mm).
    #[must_use]
    pub fn platform_scale(&self) -> f64 {
        self.platform_scale
    }
}

fn platform_scale(cables: &[CableSpec]) -> f64 {
    cables.iter().map(|c| c.attachment.norm()).fold(0.0, f64::max).max(1e-3)
}
