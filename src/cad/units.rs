//! Consistent unit systems for solver decks, and shell materials held in SI
//! (docs/method.md, "Units in solver decks"). A deck is written in the model's length unit with
//! the material converted to that unit's system; a model unit of no known system is written in
//! millimetres (mm-t-s).

use crate::error::{Error, Result};

/// A consistent system: length, mass and time units (force and stress follow from them).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UnitSystem {
    /// `mm-t-s`, `m-kg-s`, `cm-g-s`, `in-lbf-s`.
    pub name: &'static str,
    /// What each quantity is in, for the deck's header comment.
    pub describe: &'static str,
    /// The length unit in metres.
    pub metres: f64,
    /// The mass unit in kilograms.
    pub kg: f64,
}

/// 1 lbf·s²/in in kg: 4.4482216152605 N / 0.0254 m/s².
const SLINCH_KG: f64 = 4.448_221_615_260_5 / 0.0254;

/// The systems a deck can be written in.
pub const SYSTEMS: [UnitSystem; 4] = [
    UnitSystem {
        name: "mm-t-s",
        describe: "length mm, mass t, time s, force N, stress MPa, density t/mm^3",
        metres: 1e-3,
        kg: 1e3,
    },
    UnitSystem {
        name: "m-kg-s",
        describe: "SI: length m, mass kg, time s, force N, stress Pa, density kg/m^3",
        metres: 1.0,
        kg: 1.0,
    },
    UnitSystem {
        name: "cm-g-s",
        describe: "length cm, mass g, time s, force dyn, stress dyn/cm^2, density g/cm^3",
        metres: 1e-2,
        kg: 1e-3,
    },
    UnitSystem {
        name: "in-lbf-s",
        describe: "length in, mass lbf s^2/in, time s, force lbf, stress psi, density lbf s^2/in^4",
        metres: 0.0254,
        kg: SLINCH_KG,
    },
];

impl UnitSystem {
    /// The system named `name`.
    pub fn named(name: &str) -> Option<UnitSystem> {
        SYSTEMS
            .iter()
            .find(|s| s.name.eq_ignore_ascii_case(name))
            .copied()
    }

    /// The deck's system for a model whose length unit is `metres_per_unit` metres, and the
    /// factor from model lengths to the system's: 1 where the unit is a system's own, else the
    /// lengths go to millimetres.
    pub fn for_model(metres_per_unit: f64) -> (UnitSystem, f64) {
        let own = SYSTEMS
            .iter()
            .find(|s| (s.metres - metres_per_unit).abs() <= 1e-9 * s.metres);
        match own {
            Some(s) => (*s, 1.0),
            None => (SYSTEMS[0], metres_per_unit / SYSTEMS[0].metres),
        }
    }

    /// What a deck's header comment says: the system, its units, and how lengths were written
    /// (`scale` from [`UnitSystem::for_model`]).
    pub fn header(&self, scale: f64) -> String {
        let lengths = if scale == 1.0 {
            "lengths in the model's unit".to_string()
        } else {
            format!("lengths converted from the model's unit by x{scale}")
        };
        format!("{} ({}); {lengths}", self.name, self.describe)
    }

    /// A stress (or modulus) in Pa, in this system.
    pub fn stress(&self, pa: f64) -> f64 {
        pa * self.metres / self.kg
    }

    /// A density in kg/m³, in this system.
    pub fn density(&self, kg_per_m3: f64) -> f64 {
        kg_per_m3 * self.metres.powi(3) / self.kg
    }
}

/// A shell material, in SI.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    pub name: String,
    /// Young's modulus, Pa.
    pub e: f64,
    pub nu: f64,
    /// Density, kg/m³.
    pub rho: f64,
}

impl Default for Material {
    /// Steel: E 210 GPa, ν 0.3, ρ 7850 kg/m³.
    fn default() -> Self {
        Material {
            name: "steel".into(),
            e: 2.1e11,
            nu: 0.3,
            rho: 7850.0,
        }
    }
}

impl Material {
    /// A known material by name: steel, aluminium (aluminum).
    pub fn named(name: &str) -> Option<Material> {
        let (e, nu, rho) = match name.to_ascii_lowercase().as_str() {
            "steel" => (2.1e11, 0.3, 7850.0),
            "aluminium" | "aluminum" => (7.0e10, 0.33, 2700.0),
            _ => return None,
        };
        Some(Material {
            name: name.to_ascii_lowercase(),
            e,
            nu,
            rho,
        })
    }

    /// A material by name, or by explicit values `E=…,nu=…,rho=…,system=mm-t-s` (the system
    /// the values are in must be named; `name=` is optional).
    pub fn parse(text: &str) -> Result<Material> {
        if let Some(m) = Material::named(text.trim()) {
            return Ok(m);
        }
        let bad = |what: String| Error::Options(format!("material '{text}': {what}"));
        if !text.contains('=') {
            return Err(bad(
                "unknown material (known: steel, aluminium; or E=…,nu=…,rho=…,system=…)".into(),
            ));
        }
        let (mut e, mut nu, mut rho, mut system, mut name) = (None, None, None, None, None);
        for part in text.split(',') {
            let (k, v) = part
                .split_once('=')
                .ok_or_else(|| bad(format!("'{part}' is not key=value")))?;
            let (k, v) = (k.trim(), v.trim());
            let num = || -> Result<f64> {
                v.parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| bad(format!("{k}={v} is not a number")))
            };
            match k.to_ascii_lowercase().as_str() {
                "e" => e = Some(num()?),
                "nu" => nu = Some(num()?),
                "rho" => rho = Some(num()?),
                "system" | "units" => {
                    system = Some(UnitSystem::named(v).ok_or_else(|| {
                        bad(format!(
                            "unknown unit system '{v}' (known: {})",
                            system_names()
                        ))
                    })?)
                }
                "name" => name = Some(v.to_string()),
                _ => return Err(bad(format!("unknown key '{k}' (E, nu, rho, system, name)"))),
            }
        }
        let (Some(e), Some(nu), Some(rho)) = (e, nu, rho) else {
            return Err(bad("give E, nu and rho".into()));
        };
        let Some(system) = system else {
            return Err(bad(format!(
                "name the unit system of E and rho (system={})",
                system_names()
            )));
        };
        if !(e > 0.0 && rho > 0.0 && nu > -1.0 && nu < 0.5) {
            return Err(bad(
                "E and rho must be positive and nu within (-1, 0.5)".into()
            ));
        }
        Ok(Material {
            name: name.unwrap_or_else(|| "material".into()),
            e: e * system.kg / system.metres,
            nu,
            rho: rho * system.kg / system.metres.powi(3),
        })
    }
}

fn system_names() -> String {
    SYSTEMS.iter().map(|s| s.name).collect::<Vec<_>>().join("|")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-9 * b.abs()
    }

    #[test]
    fn steel_in_every_system() {
        let s = Material::default();
        let [mm, m, cm, inch] = SYSTEMS;
        assert!(close(mm.stress(s.e), 210000.0) && close(mm.density(s.rho), 7.85e-9));
        assert!(close(m.stress(s.e), 2.1e11) && close(m.density(s.rho), 7850.0));
        assert!(close(cm.stress(s.e), 2.1e12) && close(cm.density(s.rho), 7.85));
        // 30.46 Msi, 7.35e-4 lbf s^2/in^4
        assert!(
            (inch.stress(s.e) - 3.0458e7).abs() < 1e3,
            "{}",
            inch.stress(s.e)
        );
        assert!((inch.density(s.rho) - 7.3455e-4).abs() < 1e-7);
    }

    #[test]
    fn a_model_unit_picks_its_system_or_millimetres() {
        assert_eq!(UnitSystem::for_model(0.001).0.name, "mm-t-s");
        assert_eq!(UnitSystem::for_model(1.0).0.name, "m-kg-s");
        assert_eq!(UnitSystem::for_model(0.0254).0.name, "in-lbf-s");
        let (s, k) = UnitSystem::for_model(0.3048);
        assert_eq!(s.name, "mm-t-s");
        assert!(close(k, 304.8));
    }

    #[test]
    fn explicit_values_name_their_system() {
        let m = Material::parse("E=210000,nu=0.3,rho=7.85e-9,system=mm-t-s").unwrap();
        assert!(close(m.e, 2.1e11) && close(m.rho, 7850.0));
        assert!(Material::parse("E=210000,nu=0.3,rho=7.85e-9").is_err());
        assert!(Material::parse("E=x,nu=0.3,rho=1,system=m-kg-s").is_err());
        assert!(Material::parse("unobtainium").is_err());
        assert_eq!(Material::parse("Aluminum").unwrap().name, "aluminum");
    }
}
