//! The example scene shipped as `assets/default.toml`.

use super::{
    Axis, Fill, Fluid, Guards, Heads, Motion, Output, Physics, Resolution, Rotation, Scene, Tank,
    Time,
};

impl Scene {
    /// The example scene shipped as `assets/default.toml`: the seed's
    /// horizontal cylinder (R = 0.175 m, L = 0.89 m, flat heads) half full of
    /// water, pitched 3 degrees about `y` at 0.57 Hz, coarse enough
    /// (8 particles across the depth) for a short CPU run.
    pub fn default_scene() -> Scene {
        Scene {
            name: "default".into(),
            description: "Seed tank half full of water, pitched 3 deg at 0.57 Hz (coarse)".into(),
            tank: Tank::Cylinder {
                radius: 0.175,
                length: 0.89,
                axis: Axis::X,
                heads: Heads::Flat,
                crown_radius: None,
                knuckle_radius: None,
                baffles: Vec::new(),
            },
            fill: Fill {
                level: Some(0.0),
                ..Fill::default()
            },
            resolution: Resolution {
                particles_across_depth: Some(8.0),
                ..Resolution::default()
            },
            fluid: Fluid::default(),
            gravity: [0.0, 0.0, -9.81],
            physics: Physics::default(),
            motion: Motion {
                pivot: [0.0; 3],
                rotation: Some(Rotation {
                    axis: [0.0, 1.0, 0.0],
                    amplitude_deg: 3.0,
                    frequency: 0.57,
                    start: 0.5,
                    ramp_periods: 1.0,
                    phase_deg: 0.0,
                }),
                translation: None,
                table: None,
            },
            output: Output {
                snapshot_interval: Some(0.05),
                ..Output::default()
            },
            time: Time {
                end: Some(1.5),
                ..Time::default()
            },
            guards: Guards::default(),
            obstacles: Vec::new(),
            probes: Vec::new(),
        }
    }
}
