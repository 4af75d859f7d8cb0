//! The immutable description of a six-cable manipulator (Pinocchio's
//! "Model"): geometry, cables and load. It is `Send + Sync`; per-thread
//! scratch state lives in [`crate::Data`].

use std::sync::OnceLock;

use nalgebra::{Matrix6, Vector3};

use crate::catenary::Cable;
use crate::error::{positive, CableError, Result};
use crate::pose::Pose;

/// Number of cables of the manipulators this crate solves.
pub const N_CABLES: usize = 6;

/// A six-cable parallel manipulator holding one rigid platform.
#[derive(Debug, Clone, PartialEq)]
pub struct Manipulator {
    towers: [Vector3<f64>; N_CABLES],
    platform_points: Vec<Vector3<f64>>,
    attachment: [usize; N_CABLES],
    cables: [Cable; N_CABLES],
    mass: f64,
    gravity: f64,
    home: Pose,
    ground: f64,
    /// d IK_line / d q at `home`, computed on first use (FK's seed).
    home_jacobian: OnceLock<Matrix6<f64>>,
}

/// The FAST 40 m similarity model of the paper's Table 1.
pub mod fast {
    /// Platform radius r_a (m).
    pub const PLATFORM_RADIUS_M: f64 = 0.5;
    /// Radius of the tower circle r_b (m).
    pub const TOWER_RADIUS_M: f64 = 20.0;
    /// Tower height (m).
    pub const TOWER_HEIGHT_M: f64 = 18.0;
    /// Cable diameter (m).
    pub const CABLE_DIAMETER_M: f64 = 0.008;
    /// Cable linear density per unstrained metre (kg/m).
    pub const CABLE_DENSITY_KG_PER_M: f64 = 0.5145;
    /// Platform mass (kg).
    pub const PLATFORM_MASS_KG: f64 = 213.0;
    /// Young's modulus of the cable (Pa).
    pub const YOUNGS_MODULUS_PA: f64 = 1.6e11;
    /// Standard gravity (m/s^2).
    pub const GRAVITY_M_PER_S2: f64 = 9.81;
    /// Height of the ground (the reflector's bottom, the frame origin) (m).
    pub const GROUND_Z_M: f64 = 0.0;
    /// FK's default starting pose: above the lowest point of the workspace (m, rad).
    pub const HOME_POSE: [f64; 6] = [0.0, 0.0, 8.9, 0.0, 0.0, 0.0];
}

impl Manipulator {
    /// A manipulator from its parts.
    ///
    /// * `towers`: the fixed cable exit points B_i in the inertial frame (m).
    /// * `platform_points`: the anchor points a_j in the platform frame (m).
    /// * `attachment`: for each cable, the index of its platform point.
    /// * `cables`: EA and w of each cable.
    /// * `mass`: platform mass (kg); `gravity`: g (m/s^2).
    /// * `home`: the pose FK starts from when given no guess.
    ///
    /// # Errors
    /// [`CableError::InvalidInput`] naming the first unusable field.
    pub fn new(
        towers: [[f64; 3]; N_CABLES],
        platform_points: &[[f64; 3]],
        attachment: [usize; N_CABLES],
        cables: [Cable; N_CABLES],
        mass: f64,
        gravity: f64,
        home: Pose,
    ) -> Result<Self> {
        for (name, values) in [
            ("towers", towers.as_flattened()),
            ("platform_points", platform_points.as_flattened()),
        ] {
            for &v in values {
                crate::error::finite(name, v)?;
                // 1000 km: no cable robot, and beyond it forces leave floating point.
                if v.abs() > 1e6 {
                    return Err(CableError::InvalidInput {
                        name,
                        value: v,
                        reason: "coordinates must be within +-1e6 m",
                    });
                }
            }
        }
        if platform_points.is_empty() {
            return Err(CableError::InvalidInput {
                name: "platform_points",
                value: 0.0,
                reason: "at least one platform point is needed",
            });
        }
        for &a in &attachment {
            if a >= platform_points.len() {
                return Err(CableError::InvalidInput {
                    name: "attachment",
                    value: a as f64,
                    reason: "index beyond the platform points",
                });
            }
        }
        for (i, a) in towers.iter().enumerate() {
            for b in &towers[i + 1..] {
                if a == b {
                    return Err(CableError::InvalidInput {
                        name: "towers",
                        value: a[0],
                        reason: "two tower points coincide",
                    });
                }
            }
        }
        let mut checked = cables;
        for (c, out) in cables.iter().zip(checked.iter_mut()) {
            *out = Cable::new(c.ea, c.w)?;
        }
        for v in home {
            crate::error::finite("home", v)?;
        }
        Ok(Self {
            towers: towers.map(Vector3::from),
            platform_points: platform_points.iter().copied().map(Vector3::from).collect(),
            attachment,
            cables: checked,
            mass: positive("mass", mass)?,
            gravity: positive("gravity", gravity)?,
            home,
            ground: f64::NEG_INFINITY,
            home_jacobian: OnceLock::new(),
        })
    }

    /// The FAST 40 m similarity model (Table 1) with its geometry of eqs. 18-19.
    #[must_use]
    pub fn fast() -> Self {
        use fast::*;
        use std::f64::consts::PI;
        let towers = std::array::from_fn(|i| {
            let a = i as f64 * PI / 3.0;
            [TOWER_RADIUS_M * a.cos(), TOWER_RADIUS_M * a.sin(), TOWER_HEIGHT_M]
        });
        let points: Vec<[f64; 3]> = (1..=3)
            .map(|j| {
                let a = (4 * j - 3) as f64 * PI / 6.0;
                [PLATFORM_RADIUS_M * a.cos(), PLATFORM_RADIUS_M * a.sin(), 0.0]
            })
            .collect();
        let ea = YOUNGS_MODULUS_PA * PI * CABLE_DIAMETER_M * CABLE_DIAMETER_M / 4.0;
        let cable = Cable {
            ea,
            w: CABLE_DENSITY_KG_PER_M * GRAVITY_M_PER_S2,
        };
        Self {
            towers: towers.map(Vector3::from),
            platform_points: points.into_iter().map(Vector3::from).collect(),
            attachment: [0, 0, 1, 1, 2, 2],
            cables: [cable; N_CABLES],
            mass: PLATFORM_MASS_KG,
            gravity: GRAVITY_M_PER_S2,
            home: HOME_POSE,
            ground: GROUND_Z_M,
            home_jacobian: OnceLock::new(),
        }
    }

    /// Tower points B_i (m), inertial frame.
    #[must_use]
    pub fn towers(&self) -> &[Vector3<f64>; N_CABLES] {
        &self.towers
    }
    /// Platform points a_j (m), platform frame.
    #[must_use]
    pub fn platform_points(&self) -> &[Vector3<f64>] {
        &self.platform_points
    }
    /// Platform point index of each cable.
    #[must_use]
    pub fn attachment(&self) -> &[usize; N_CABLES] {
        &self.attachment
    }
    /// The cables' EA and w.
    #[must_use]
    pub fn cables(&self) -> &[Cable; N_CABLES] {
        &self.cables
    }
    /// Platform mass (kg).
    #[must_use]
    pub fn mass(&self) -> f64 {
        self.mass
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

    /// d IK_line / d q at the home pose (m per m or rad), FK's first
    /// Jacobian; computed once per model.
    #[must_use]
    pub fn home_jacobian(&self) -> Matrix6<f64> {
        *self
            .home_jacobian
            .get_or_init(|| crate::fk::home_inverse_jacobian(self))
    }

    /// A length scale of the platform for scaling moments (m).
    #[must_use]
    pub fn platform_scale(&self) -> f64 {
        self.platform_points
            .iter()
            .map(|p| p.norm())
            .fold(0.0, f64::max)
            .max(1e-3)
    }
}
