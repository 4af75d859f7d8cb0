//! One cable's properties: its own keys over the `[cable]` defaults.

use toml::{Table, Value};

use super::fields::{fail, value, Read};
use crate::catenary::Cable;
use crate::model::CableSpec;

/// The keys a cable may set, in `[cable]` or in its own table.
pub(super) const CABLE_KEYS: &[&str] = &[
    "diameter_m",
    "density_kg_per_m",
    "youngs_modulus_pa",
    "ea_n",
    "weight_n_per_m",
    "tension_min_n",
    "tension_max_n",
    "pulley",
    "damping_n_s",
];

/// Where a cable's properties come from: `own`, its own table (the
/// `[cable]` defaults themselves for the layouts without one), named
/// `at` in messages, and `merged`, its own keys over the defaults.
pub(super) struct Keys<'a> {
    pub(super) at: &'a str,
    pub(super) own: &'a Table,
    pub(super) merged: &'a Table,
}

impl Keys<'_> {
    /// The field `key` is read from: the cable's own where it sets it.
    fn field(&self, key: &str) -> String {
        if self.own.contains_key(key) {
            format!("{}.{key}", self.at)
        } else {
            format!("cable.{key}")
        }
    }

    /// `key` as a finite number (positive where asked), or `default` where
    /// neither the cable nor the defaults set it (missing without one).
    fn number(&self, key: &str, positive: bool, default: Option<f64>) -> Read<f64> {
        match (self.merged.get(key), default) {
            (Some(v), _) => value(v, &self.field(key), positive),
            (None, Some(d)) => Ok(d),
            (None, None) => fail(self.field(key), None, "missing"),
        }
    }

    /// The table that says how a quantity is given, among `keys`: the
    /// cable's own where it sets any of them, else the merged one.
    fn deciding(&self, keys: &[&str]) -> &Table {
        if keys.iter().any(|k| self.own.contains_key(*k)) {
            self.own
        } else {
            self.merged
        }
    }

    fn ea(&self) -> Read<f64> {
        let from = self.deciding(&["ea_n", "diameter_m", "youngs_modulus_pa"]);
        if let Some(v) = from.get("ea_n") {
            if from.contains_key("diameter_m") || from.contains_key("youngs_modulus_pa") {
                let why = "give ea_n or diameter_m with youngs_modulus_pa, not both";
                return fail(format!("{}.ea_n", self.at), Some(v), why);
            }
            return self.number("ea_n", true, None);
        }
        let d = self.number("diameter_m", true, None)?;
        let e = self.number("youngs_modulus_pa", true, None)?;
        let ea = e * std::f64::consts::PI * d * d / 4.0;
        if !(ea.is_finite() && ea > 0.0) {
            return fail(
                format!("{}.diameter_m and youngs_modulus_pa", self.at),
                Some(&Value::Array(vec![Value::Float(d), Value::Float(e)])),
                "give an axial stiffness E pi d^2 / 4 beyond floating point range",
            );
        }
        Ok(ea)
    }

    fn w(&self, gravity: f64) -> Read<f64> {
        let from = self.deciding(&["weight_n_per_m", "density_kg_per_m"]);
        if let Some(v) = from.get("weight_n_per_m") {
            if from.contains_key("density_kg_per_m") {
                let why = "give weight_n_per_m or density_kg_per_m, not both";
                return fail(format!("{}.weight_n_per_m", self.at), Some(v), why);
            }
            return self.number("weight_n_per_m", true, None);
        }
        let rho = self.number("density_kg_per_m", true, None)?;
        let w = rho * gravity;
        if !(w.is_finite() && w > 0.0) {
            return fail(
                format!("{}.density_kg_per_m and environment.gravity_m_per_s2", self.at),
                Some(&Value::Array(vec![Value::Float(rho), Value::Float(gravity)])),
                "give a weight rho g beyond floating point range",
            );
        }
        Ok(w)
    }

    /// The pulley's radius (m), 0 without one.
    fn pulley(&self) -> Read<f64> {
        let Some(p) = self.merged.get("pulley") else {
            return Ok(0.0);
        };
        let field = self.field("pulley");
        let radius = match p.as_table() {
            Some(t) if t.len() == 1 => t.get("radius_m"),
            _ => None,
        };
        let Some(radius) = radius else {
            return fail(field, Some(p), "must be a table { radius_m = ... }");
        };
        let field = format!("{field}.radius_m");
        let r = value(radius, &field, false)?;
        if r < 0.0 {
            return fail(field, Some(radius), "must be >= 0");
        }
        Ok(r)
    }

    /// The cable between `anchor` and `attachment` with these properties.
    pub(super) fn spec(&self, anchor: [f64; 3], attachment: [f64; 3], gravity: f64) -> Read<CableSpec> {
        let ea = self.ea()?;
        let w = self.w(gravity)?;
        let t_min = self.number("tension_min_n", false, Some(0.0))?;
        if t_min < 0.0 {
            return fail(
                self.field("tension_min_n"),
                self.merged.get("tension_min_n"),
                "must be >= 0",
            );
        }
        let t_max = self.number("tension_max_n", true, Some(f64::INFINITY))?;
        if t_max <= t_min {
            return fail(
                self.field("tension_max_n"),
                self.merged.get("tension_max_n"),
                "must exceed tension_min_n",
            );
        }
        let radius = self.pulley()?;
        let damping = self.number("damping_n_s", false, Some(0.0))?;
        if damping < 0.0 {
            return fail(
                self.field("damping_n_s"),
                self.merged.get("damping_n_s"),
                "must be >= 0",
            );
        }
        Ok(CableSpec::new(anchor, attachment, Cable { ea, w })
            .with_limits(t_min, t_max)
            .with_pulley(radius)
            .with_damping(damping))
    }
}
