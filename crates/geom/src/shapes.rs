//! Analytic tanks.

/// Heads of a cylindrical tank.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Heads {
    Flat,
}

/// Axis of a cylindrical tank.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CylinderAxis {
    X,
    Z,
}

/// An analytic tank shape.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    Sphere { radius: f64 },
}
