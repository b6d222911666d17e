//! A continuous density field, for references that are not samples.
//!
//! A phantom known in closed form (the Marschner–Lobb ripples of DESIGN.md
//! §7) can be ray cast from its formula instead of from its samples, with
//! everything else — transfer function, step, shading, compositing — the
//! ray caster's own. The difference between that image and a method's is
//! then the method's whole error, reconstruction included, not only its
//! distance from the sampled reference.

/// Densities at any point of the volume's box.
pub trait Field: Sync + core::fmt::Debug {
    /// The density in `[0, 1]` at `p` in index space (sample `i` sits at
    /// `i`, the box is `[0, n-1]` along each axis). Called at points inside
    /// the box and, for central-difference gradients, up to the shading
    /// offset outside it. Values outside `[0, 1]` are clamped, NaN is 0.
    fn density(&self, p: [f64; 3]) -> f64;
}
