/**
 * # The κ geometry kernel (TypeScript mirror of `server/kappa-geom`)
 *
 * Pure functions, no DOM, no I/O. The math is `shared/GEOMETRY.md` (§n below); the contract
 * that keeps this kernel equal to the Rust one is `shared-proto/GEOMETRY-CONFORMANCE.md`.
 *
 * ## Layout
 * - `complex`      — `{ re, im }` values (`MutComplex` outputs) with a fixed operation order.
 * - `trig`         — κ-trigonometry `tanK sinK cosK arctanK arcsinK`, series near κx² = 0 (§1).
 * - `metric`       — λ, `distance` in the stable forms, `embed` (the model point X), lines (§2, §4).
 * - `isometry`     — the one record type `(α, β, ε)` (`Isometry` / `MutIsometry`): product with
 *                    the parity rule, inverse, apply, position, G', push-forwards (§3).
 * - `pose`         — `{ a, θ, ε }` ↔ isometry, heading, rotations, forward translations, mirrors,
 *                    the rescaling of §8 (i) (§3).
 * - `motion`       — twists `(ω, v)`, `exp`, `log` (§5).
 * - `integrate`    — the simulation's ship step and drift (`kappa_sim::integrate`), for prediction.
 * - `constructions`— `T_a`, `T_a⁻¹`, geodesic points, midpoint, half-turn, bisector reflection,
 *                    geodesic circle, Klein coordinate (§4).
 * - `surface`      — the torus, RP² and the genus-2 octagon from `surfaces.generated.ts`:
 *                    reduction, ghosts, surface distance, nearest lifts, tile adjacency (§7).
 * - `interpolate`  — snapshot interpolation on a surface (§5 "Client interpolation"), the only one.
 * - `conformance-core`, `conformance-compare`, `conformance` — the contract's query process.
 *
 * ## Conventions
 * - Chart z ∈ ℂ with `ds = 2|dz|/(1 + κ|z|²)`, Gauss curvature κ (any real; the surfaces use
 *   κ = 0, +1, −1). κ < 0: the disk `|z| < 1/√−κ`; κ > 0: the whole plane plus ∞.
 * - An isometry `(α, β)` is normalised, `|α|² + κ|β|² = 1`, and acts by
 *   `z ↦ (αz + β)/(−κβ̄z + ᾱ)`; `±(α, β)` is the same map. Every product is renormalised.
 * - Parity ε = 1 means `z ↦ G(z̄)`: orientation reversing (RP²'s antipodal map J, mirrored
 *   bodies). Products: `(A₁,ε₁)(A₂,ε₂) = (A₁·conj^{ε₁}(A₂), ε₁ ⊕ ε₂)`.
 * - Poses act on the left of body coordinates: `P(0)` is the position, `P·exp(tξ)` the motion;
 *   deck elements act on the left of poses (`P ← g·P`).
 * - Allocation-free by construction: every operation on the frame loop or the wire path has an
 *   `*Into(…, out)` form (or `*InPlace`) that writes a caller-owned record in the Rust kernel's
 *   operation order (`server/kappa-geom`), so that the same functions serve drawing and
 *   bit-exact prediction (`net.json`); `out` may alias an input. The value-returning forms
 *   (`compose`, `exp`, `Surface.reducePose`, …) are thin wrappers. This is the client's only
 *   copy of products, reductions, exp/log and interpolation: `net/` and `render/` call it.
 * - Kernel functions check no preconditions (they are documented); the conformance dispatcher
 *   validates its inputs.
 */

export * from './complex';
export * from './trig';
export * from './metric';
export * from './isometry';
export * from './pose';
export * from './motion';
export * from './integrate';
export * from './constructions';
export * from './errors';
export * from './surface';
export * from './interpolate';
