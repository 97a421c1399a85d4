//! Conversions at the edge: JS objects to serde configs (refusing unknown fields), results to
//! plain JS objects, decisions to objects of typed arrays.

use js_sys::{Float32Array, Object, Reflect};
use wasm_bindgen::prelude::*;

use crate::algo::Decision;

/// Deserialize an optional serde config; `undefined` or `null` gives the default.
///
/// The object goes through `JSON.stringify` and serde_json rather than serde-wasm-bindgen's
/// deserializer, because that one reads only the fields it knows and so cannot refuse a misspelt
/// field; configs are small plain objects, so the detour costs nothing. Errors name the field.
pub(crate) fn from_js<T: serde::de::DeserializeOwned + Default>(
    v: JsValue,
    what: &str,
) -> Result<T, JsError> {
    if v.is_undefined() || v.is_null() {
        return Ok(T::default());
    }
    if let Some(x) = v.as_f64().filter(|x| !x.is_finite()) {
        // JSON.stringify would turn it into null, which reads as "not given"
        return Err(JsError::new(&format!(
            "invalid {what}: {x} is not a finite number"
        )));
    }
    let text: String = js_sys::JSON::stringify(&v)
        .map_err(|_| JsError::new(&format!("invalid {what}: not serialisable as JSON")))?
        .into();
    from_json(&text, what)
}

/// [`from_js`] of JSON text.
fn from_json<T: serde::de::DeserializeOwned>(text: &str, what: &str) -> Result<T, JsError> {
    parse_json(text, what).map_err(|m| JsError::new(&m))
}

/// JSON text as a `T`, or a message naming `what` and the field.
fn parse_json<T: serde::de::DeserializeOwned>(text: &str, what: &str) -> Result<T, String> {
    let mut de = serde_json::Deserializer::from_str(text);
    serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        // serde_json appends " at line 1 column N" of the JSON text, meaningless to the caller.
        let msg = e.into_inner().to_string();
        let msg = msg.split(" at line ").next().unwrap_or(&msg).to_string();
        if path == "." {
            format!("invalid {what}: {msg}")
        } else {
            format!("invalid {what}: field `{path}`: {msg}")
        }
    })
}

/// A config object: `undefined`/`null` is `{}`, anything but a plain object is an error.
pub(crate) fn object_from_js(v: JsValue, what: &str) -> Result<serde_json::Value, JsError> {
    if v.is_undefined() || v.is_null() {
        return Ok(serde_json::json!({}));
    }
    if !v.is_object() || js_sys::Array::is_array(&v) {
        return Err(JsError::new(&format!("invalid {what}: expected an object")));
    }
    from_js(v, what)
}

/// Serialize a value into a plain JS object.
pub(crate) fn to_js<T: serde::Serialize>(v: &T) -> Result<JsValue, JsError> {
    v.serialize(&serde_wasm_bindgen::Serializer::json_compatible())
        .map_err(|e| JsError::new(&e.to_string()))
}

/// Set `key` of `o` (for result objects holding typed arrays).
fn set(o: &Object, key: &str, v: JsValue) -> Result<(), JsError> {
    Reflect::set(o, &key.into(), &v)
        .map(|_| ())
        .map_err(|_| JsError::new("cannot build the result object"))
}

/// A `Decision` (and, for `step`, the selected label) as a JS object with typed arrays.
pub(crate) fn decision_to_js(d: &Decision, selected: Option<usize>) -> Result<JsValue, JsError> {
    let o = Object::new();
    set(&o, "action", Float32Array::from(&d.action[..]).into())?;
    match selected {
        Some(s) => {
            set(&o, "label", JsValue::from(s as u32))?;
            set(&o, "argmax", JsValue::from(d.label as u32))?;
        }
        None => set(&o, "label", JsValue::from(d.label as u32))?,
    }
    set(
        &o,
        "probabilities",
        Float32Array::from(&d.probabilities[..]).into(),
    )?;
    Ok(o.into())
}

/// A required serde value (a string enum, a number) from JS.
pub(crate) fn from_value<T: serde::de::DeserializeOwned>(
    v: JsValue,
    what: &str,
) -> Result<T, JsError> {
    let text: String = js_sys::JSON::stringify(&v)
        .ok()
        .and_then(|s| s.as_string())
        .ok_or_else(|| JsError::new(&format!("invalid {what}: expected a value")))?;
    from_json(&text, what)
}

#[cfg(test)]
mod tests {
    use super::parse_json;
    use crate::sim::SimConfig;

    #[test]
    fn json_errors_name_the_field_without_the_json_position() {
        let e = parse_json::<SimConfig>(r#"{"idm": {"timeHeadway": "x"}}"#, "Simulator config")
            .unwrap_err();
        assert!(
            e.starts_with("invalid Simulator config: field `idm.timeHeadway`: invalid type"),
            "{e}"
        );
        assert!(!e.contains("line 1"), "{e}");
        let e = parse_json::<SimConfig>(r#"{"dencity": 3}"#, "cfg").unwrap_err();
        assert!(e.contains("unknown field `dencity`"), "{e}");
        let e = parse_json::<crate::algo::Preset>(r#""huge""#, "preset").unwrap_err();
        assert!(
            e.starts_with("invalid preset: unknown variant `huge`"),
            "{e}"
        );
    }
}
