//! Command-line description of an analytic tank.

use anyhow::{bail, Result};
use clap::Args;
use slosh_geom::{CylinderAxis, Heads, Shape};

/// Analytic tank flags (used when no mesh file is given).
#[derive(Args, Debug, Clone)]
pub struct ShapeArgs {
    /// cylinder, box or sphere.
    #[arg(long, default_value = "cylinder")]
    pub shape: String,
    /// Radius of a cylinder or sphere (m).
    #[arg(long, default_value_t = 0.175)]
    pub radius: f64,
    /// Straight length of a cylinder (m), heads excluded.
    #[arg(long, default_value_t = 0.89)]
    pub length: f64,
    /// Cylinder axis: x (horizontal) or z (vertical).
    #[arg(long, default_value = "x")]
    pub axis: String,
    /// Cylinder heads: flat, hemispherical, ellipsoidal (2:1) or torispherical.
    #[arg(long, default_value = "flat")]
    pub heads: String,
    /// Crown radius of torispherical heads (m); default the diameter.
    #[arg(long)]
    pub crown_radius: Option<f64>,
    /// Knuckle radius of torispherical heads (m); default 10 % of the diameter.
    #[arg(long)]
    pub knuckle_radius: Option<f64>,
    /// Box edge lengths `X,Y,Z` (m).
    #[arg(long, value_delimiter = ',', num_args = 3)]
    pub size: Option<Vec<f64>>,
}

impl ShapeArgs {
    /// The geometry layer's shape, validated.
    pub fn to_geom(&self) -> Result<Shape> {
        let shape = match self.shape.as_str() {
            "cylinder" => {
                let axis = match self.axis.as_str() {
                    "x" => CylinderAxis::X,
                    "z" => CylinderAxis::Z,
                    other => bail!("--axis: expected x or z, got `{other}`"),
                };
                let heads = match self.heads.as_str() {
                    "flat" => Heads::Flat,
                    "hemispherical" => Heads::Hemispherical,
                    "ellipsoidal" => Heads::Ellipsoidal,
                    "torispherical" => {
                        let (crown, knuckle) = Heads::torispherical_radii(
                            self.radius,
                            self.crown_radius,
                            self.knuckle_radius,
                        );
                        Heads::Torispherical { crown, knuckle }
                    }
                    other => bail!(
                        "--heads: expected flat, hemispherical, ellipsoidal or torispherical, got `{other}`"
                    ),
                };
                Shape::Cylinder {
                    radius: self.radius,
                    length: self.length,
                    axis,
                    heads,
                }
            }
            "box" => {
                let Some(s) = &self.size else {
                    bail!("--shape box needs --size X,Y,Z");
                };
                Shape::Box {
                    size: [s[0], s[1], s[2]],
                }
            }
            "sphere" => Shape::Sphere {
                radius: self.radius,
            },
            other => bail!("--shape: expected cylinder, box or sphere, got `{other}`"),
        };
        shape.validate()?;
        Ok(shape)
    }

    /// One-line description for summaries.
    pub fn describe(&self) -> String {
        match self.shape.as_str() {
            "cylinder" => format!(
                "cylinder R = {} m, L = {} m, axis {}, {} heads",
                self.radius, self.length, self.axis, self.heads
            ),
            "box" => format!("box {:?} m", self.size.clone().unwrap_or_default()),
            _ => format!("sphere R = {} m", self.radius),
        }
    }
}
