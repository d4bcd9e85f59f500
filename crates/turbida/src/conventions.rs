//! Every convention of the renderer, written once. Tests elsewhere pin each one.
//!
//! * **Directions** point *away* from the vertex they belong to: `wo` towards where the path
//!   came from (the camera side), `wi` towards the light / next vertex (pbrt-v4).
//! * **Phase functions** take `cos θ = dot(wo, wi)` with both directions pointing away from the
//!   scattering point; Henyey–Greenstein with g > 0 scatters *forward*, i.e. peaks at
//!   `wi = −wo` (pbrt-v4 `HenyeyGreenstein(Dot(wo, wi), g)` with `1 + g² + 2g cos θ`).
//! * **Units**: lengths in scene units; σa, σs, σt in 1/scene-unit; wavelengths in nm;
//!   angles in scene files in degrees; radiance in W·sr⁻¹·m⁻²·nm⁻¹ up to a global scale.
//! * **Spectra**: 4 wavelengths per path in [`LAMBDA_MIN`, `LAMBDA_MAX`] nm. RGB inputs are
//!   linear Rec.709 and upsampled by Jakob & Hanika 2019. Reflectances map to bounded
//!   sigmoid spectra; unbounded quantities (σt, radiance) are scaled into the table's range;
//!   emitters given in RGB are multiplied by the CIE D65 illuminant normalised to unit
//!   luminance, so an emitter of RGB (1,1,1) seen directly gives pixel (1,1,1).
//! * **Film**: accumulates CIE 1931 XYZ, Y normalised by ∫ȳ dλ (a constant spectrum of 1
//!   gives Y = 1), and writes linear Rec.709 primaries with D65 white (`XYZ_TO_LINEAR_SRGB`).
//! * **Camera space**: Mitsuba's; the camera looks along local +z, +y is up, +x is left in the
//!   image (Mitsuba `look_at`). Pixel (0,0) is the top-left of the image.
//! * **Equirectangular maps** (Mitsuba `envmap`): for a local direction d,
//!   u = atan2(d.x, −d.z)/(2π) wrapped to [0, 1), v = acos(d.y)/π; texel lookup at
//!   (u·W − ½, v·(H − 1)), i.e. row 0 is exactly +Y and the last row exactly −Y; u = 0 looks
//!   along −Z and u = ¼ along +X (see `light::envmap`).

/// Shortest wavelength transported (nm).
pub const LAMBDA_MIN: f32 = 360.0;
/// Longest wavelength transported (nm).
pub const LAMBDA_MAX: f32 = 830.0;
