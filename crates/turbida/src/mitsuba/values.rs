//! Text → JSON value conversions for Mitsuba's typed properties. Every function returns a
//! plain message on failure; the caller attaches the file, line and element.

use serde_json::{Value, json};

/// Mitsuba separates list items by commas and/or whitespace ("0, -0.5, 0" and "16 0 0 1").
pub(crate) fn parse_numbers(text: &str) -> Result<Vec<f64>, String> {
    text.split(|c: char| c == ',' || c.is_whitespace())
        .filter(|s| !s.is_empty())
        .map(parse_float)
        .collect()
}

/// One finite float; JSON cannot carry NaN or infinity, so those are errors too.
pub(crate) fn parse_float(text: &str) -> Result<f64, String> {
    let t = text.trim();
    match t.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(format!("expected a finite number, found \"{t}\"")),
        Err(_) => Err(format!("expected a number, found \"{t}\"")),
    }
}

/// A JSON number from a finite float (checked by [`parse_float`]).
pub(crate) fn num(v: f64) -> Value {
    serde_json::Number::from_f64(v).map_or(Value::Null, Value::Number)
}

/// `<integer value>`.
pub(crate) fn parse_integer(text: &str) -> Result<Value, String> {
    let t = text.trim();
    t.parse::<i64>()
        .map(Value::from)
        .map_err(|_| format!("expected an integer, found \"{t}\""))
}

/// `<boolean value>`: Mitsuba accepts `true`/`false` in any case.
pub(crate) fn parse_boolean(text: &str) -> Result<Value, String> {
    match text.trim().to_ascii_lowercase().as_str() {
        "true" => Ok(Value::Bool(true)),
        "false" => Ok(Value::Bool(false)),
        _ => Err(format!(
            "expected \"true\" or \"false\", found \"{}\"",
            text.trim()
        )),
    }
}

/// `<rgb value>`: three numbers, or one broadcast to all channels (as Mitsuba does).
pub(crate) fn parse_rgb(text: &str) -> Result<Value, String> {
    let v = parse_numbers(text)?;
    match v.as_slice() {
        [x] => Ok(json!([num(*x), num(*x), num(*x)])),
        [r, g, b] => Ok(json!([num(*r), num(*g), num(*b)])),
        _ => Err(format!(
            "expected 1 or 3 numbers for an RGB value, found {} in \"{text}\"",
            v.len()
        )),
    }
}

/// `<spectrum value>`: a uniform number, or `λ:value` pairs in nanometres.
pub(crate) fn parse_spectrum(text: &str) -> Result<Value, String> {
    if !text.contains(':') {
        let v = parse_numbers(text)?;
        return match v.as_slice() {
            [x] => Ok(num(*x)),
            _ => Err(format!(
                "expected one number or \"wavelength:value\" pairs (\"400:0.1, 700:0.5\"), \
                 found \"{text}\""
            )),
        };
    }
    let mut pairs = Vec::new();
    let mut last = f64::NEG_INFINITY;
    for item in text.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let Some((l, v)) = item.split_once(':') else {
            return Err(format!("expected \"wavelength:value\", found \"{item}\""));
        };
        let (l, v) = (parse_float(l)?, parse_float(v)?);
        if l <= last {
            return Err(format!("wavelengths must increase, found {l} after {last}"));
        }
        last = l;
        pairs.push(json!([num(l), num(v)]));
    }
    Ok(json!({"type": "spectrum", "value": pairs}))
}

/// Exactly three numbers (a `point`, `vector` or `lookat` attribute).
pub(crate) fn parse_vec3(text: &str) -> Result<Value, String> {
    let v = parse_numbers(text)?;
    match v.as_slice() {
        [x, y, z] => Ok(json!([num(*x), num(*y), num(*z)])),
        _ => Err(format!(
            "expected 3 numbers, found {} in \"{text}\"",
            v.len()
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists_accept_commas_and_spaces() {
        assert_eq!(
            parse_numbers("0.0, -0.5,0  4").unwrap(),
            vec![0.0, -0.5, 0.0, 4.0]
        );
        assert!(parse_float("1.2.3").unwrap_err().contains("1.2.3"));
        assert_eq!(parse_rgb("0.2").unwrap(), json!([0.2, 0.2, 0.2]));
        assert!(parse_rgb("1 2").is_err());
        assert_eq!(parse_boolean("TRUE").unwrap(), json!(true));
    }

    #[test]
    fn spectra() {
        assert_eq!(parse_spectrum("2.5").unwrap(), json!(2.5));
        assert_eq!(
            parse_spectrum("400:0, 500:0.3").unwrap(),
            json!({"type": "spectrum", "value": [[400.0, 0.0], [500.0, 0.3]]})
        );
        assert!(parse_spectrum("500:1, 400:2").is_err());
        assert!(parse_spectrum("1 2").is_err());
    }
}
