//! Named indices of refraction, Mitsuba 3's table (`include/mitsuba/render/ior.h`; values
//! checked against Mitsuba 3.9.1 by loading `dielectric` with each name).

/// (name, IOR) pairs in Mitsuba's order.
pub const IOR_TABLE: [(&str, f32); 23] = [
    ("vacuum", 1.0),
    ("helium", 1.000_036),
    ("hydrogen", 1.000_132),
    ("air", 1.000_277),
    ("carbon dioxide", 1.000_45),
    ("water", 1.333),
    ("acetone", 1.36),
    ("ethanol", 1.361),
    ("carbon tetrachloride", 1.461),
    ("glycerol", 1.4729),
    ("benzene", 1.501),
    ("silicone oil", 1.520_45),
    ("bromine", 1.661),
    ("water ice", 1.31),
    ("fused quartz", 1.458),
    ("pyrex", 1.47),
    ("acrylic glass", 1.49),
    ("polypropylene", 1.49),
    ("bk7", 1.5046),
    ("sodium chloride", 1.544),
    ("amber", 1.55),
    ("pet", 1.575),
    ("diamond", 2.419),
];

/// The IOR of a named material (case-insensitive, as Mitsuba lower-cases the name).
pub fn lookup_ior(name: &str) -> Result<f32, String> {
    let key = name.to_ascii_lowercase();
    IOR_TABLE
        .iter()
        .find(|(n, _)| *n == key)
        .map(|&(_, v)| v)
        .ok_or_else(|| {
            let names: Vec<&str> = IOR_TABLE.iter().map(|(n, _)| *n).collect();
            format!(
                "unknown IOR name {name:?}; valid names are: {}",
                names.join(", ")
            )
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_and_unknown_names() {
        assert_eq!(lookup_ior("bk7"), Ok(1.5046));
        assert_eq!(lookup_ior("Water"), Ok(1.333));
        let e = lookup_ior("unobtainium").unwrap_err();
        assert!(
            e.contains("unobtainium") && e.contains("polypropylene"),
            "{e}"
        );
    }
}
