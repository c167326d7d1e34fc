//! Arguments in and results out. Everything a Python caller passes is checked here before a
//! crate sees it: arrays (numpy arrays of any real dtype, lists, tuples) of the right shape with
//! finite entries, real numbers, counts, names of the crates' enums. A wrong type raises
//! `TypeError`, a wrong shape, a non-finite number or an unknown name `ValueError`, each saying
//! "`<argument>`: expected ..., got ..." (rapier-py's `conv.rs` style).
//!
//! Results go out as owned numpy arrays (`into_pyarray`), Python numbers and dicts.

use numpy::ndarray::{Array1, Array2};
use numpy::{
    AllowTypeChange, IntoPyArray, PyArray1, PyArray2, PyArrayDescrMethods, PyArrayLikeDyn, PyUntypedArray,
    PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyOverflowError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use serde::de::DeserializeOwned;
use twolink_kin::{JointPos, Point2};

/// One pair or a batch of pairs: how `q` of shape `(2,)` or `(n, 2)` came in, so the result can
/// go out in the same shape.
#[derive(Clone, Debug, PartialEq)]
pub enum Pairs {
    /// Shape `(2,)`.
    One([f64; 2]),
    /// Shape `(n, 2)`.
    Many(Vec<[f64; 2]>),
}

impl Pairs {
    /// All pairs, one or many.
    pub fn as_slice(&self) -> &[[f64; 2]] {
        match self {
            Pairs::One(p) => std::slice::from_ref(p),
            Pairs::Many(v) => v,
        }
    }
}

fn type_name(ob: &Bound<'_, PyAny>) -> String {
    ob.get_type().name().map(|n| n.to_string()).unwrap_or_else(|_| "object".into())
}

fn short_repr(ob: &Bound<'_, PyAny>) -> String {
    let r = ob.repr().map(|r| r.to_string()).unwrap_or_else(|_| type_name(ob));
    if r.chars().count() > 60 { format!("{}...", r.chars().take(57).collect::<String>()) } else { r }
}

/// `TypeError("<name>: expected <what>, got <type>")`.
pub fn type_error(name: &str, what: &str, ob: &Bound<'_, PyAny>) -> PyErr {
    PyTypeError::new_err(format!("{name}: expected {what}, got {}", type_name(ob)))
}

/// `ValueError("<name>: expected <what>, got <got>")`.
pub fn value_error(name: &str, what: &str, got: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(format!("{name}: expected {what}, got {got}"))
}

/// A real array of any shape (converted to float64). Rejects `None`, complex, string, object
/// and other non-real dtypes with `TypeError`.
fn real_array<'py>(
    ob: &Bound<'py, PyAny>,
    name: &str,
    what: &str,
) -> PyResult<PyArrayLikeDyn<'py, f64, AllowTypeChange>> {
    if ob.is_none() {
        return Err(type_error(name, what, ob));
    }
    if let Ok(a) = ob.cast::<PyUntypedArray>() {
        let kind = a.dtype().kind();
        if !matches!(kind, b'f' | b'i' | b'u') {
            let dtype = a.dtype().str().map(|s| s.to_string()).unwrap_or_default();
            return Err(PyTypeError::new_err(format!(
                "{name}: expected {what} of real numbers, got an array of dtype {dtype}"
            )));
        }
    }
    ob.extract::<PyArrayLikeDyn<'py, f64, AllowTypeChange>>().map_err(|e| {
        let py = ob.py();
        if e.is_instance_of::<PyTypeError>(py) {
            type_error(name, what, ob)
        } else {
            value_error(name, what, format!("{} ({})", short_repr(ob), e.value(py)))
        }
    })
}

/// A float as Python prints it: `nan`, `inf`, `-inf`, or Rust's shortest form.
fn py_float(v: f64) -> String {
    if v.is_nan() {
        "nan".into()
    } else if v.is_infinite() {
        if v > 0.0 { "inf".into() } else { "-inf".into() }
    } else {
        v.to_string()
    }
}

fn check_finite(name: &str, what: &str, values: &[f64]) -> PyResult<()> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(k) => Err(value_error(
            name,
            &format!("{what} of finite numbers"),
            format!("{} at flat index {k}", py_float(values[k])),
        )),
    }
}

/// An array of shape `(2,)` or `(n, 2)` with finite entries.
pub fn pairs(ob: &Bound<'_, PyAny>, name: &str) -> PyResult<Pairs> {
    const WHAT: &str = "an array of shape (2,) or (n, 2)";
    let a = real_array(ob, name, WHAT)?;
    let view = a.as_array();
    let flat: Vec<f64> = view.iter().copied().collect();
    let out = match *view.shape() {
        [2] => Pairs::One([flat[0], flat[1]]),
        [_, 2] => Pairs::Many(flat.chunks_exact(2).map(|c| [c[0], c[1]]).collect()),
        ref s => return Err(value_error(name, WHAT, format!("shape {}", fmt_shape(s)))),
    };
    check_finite(name, WHAT, &flat)?;
    Ok(out)
}

/// An array of shape `(2,)` with finite entries.
pub fn pair(ob: &Bound<'_, PyAny>, name: &str) -> PyResult<[f64; 2]> {
    const WHAT: &str = "an array of shape (2,)";
    match pairs(ob, name) {
        Ok(Pairs::One(p)) => Ok(p),
        Ok(Pairs::Many(v)) => Err(value_error(name, WHAT, format!("shape ({}, 2)", v.len()))),
        Err(e) => Err(reword(ob.py(), e, "an array of shape (2,) or (n, 2)", WHAT)),
    }
}

/// An array of shape `(n, 2)` (a `(2,)` array is not accepted: a path or polygon is a list of
/// pairs).
pub fn pair_list(ob: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<[f64; 2]>> {
    const WHAT: &str = "an array of shape (n, 2)";
    match pairs(ob, name) {
        Ok(Pairs::Many(v)) => Ok(v),
        Ok(Pairs::One(_)) => Err(value_error(name, WHAT, "shape (2,)")),
        Err(e) => Err(reword(ob.py(), e, "an array of shape (2,) or (n, 2)", WHAT)),
    }
}

/// A 1-D array of finite numbers.
pub fn vector(ob: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
    const WHAT: &str = "a 1-D array";
    let a = real_array(ob, name, WHAT)?;
    let view = a.as_array();
    if view.ndim() != 1 {
        return Err(value_error(name, WHAT, format!("shape {}", fmt_shape(view.shape()))));
    }
    let v: Vec<f64> = view.iter().copied().collect();
    check_finite(name, WHAT, &v)?;
    Ok(v)
}

fn reword(py: Python<'_>, e: PyErr, from: &str, to: &str) -> PyErr {
    let msg = e.value(py).to_string().replacen(from, to, 1);
    if e.is_instance_of::<PyTypeError>(py) { PyTypeError::new_err(msg) } else { PyValueError::new_err(msg) }
}

fn fmt_shape(s: &[usize]) -> String {
    match s {
        [n] => format!("({n},)"),
        _ => format!("({})", s.iter().map(ToString::to_string).collect::<Vec<_>>().join(", ")),
    }
}

/// A real number (a Python int or float, a numpy scalar), finite.
pub fn real(ob: &Bound<'_, PyAny>, name: &str) -> PyResult<f64> {
    let v = number(ob, name)?;
    if v.is_finite() { Ok(v) } else { Err(value_error(name, "a finite number", py_float(v))) }
}

/// A real number, NaN rejected, ±inf allowed (output limits).
pub fn real_or_inf(ob: &Bound<'_, PyAny>, name: &str) -> PyResult<f64> {
    let v = number(ob, name)?;
    if v.is_nan() { Err(value_error(name, "a number (inf allowed)", "nan")) } else { Ok(v) }
}

/// Any float a number converts to. Strings, `None` and arrays of one or more dimensions are not
/// numbers here (numpy would convert a one-element array, with a deprecation warning).
fn number(ob: &Bound<'_, PyAny>, name: &str) -> PyResult<f64> {
    let array = ob.cast::<PyUntypedArray>().is_ok_and(|a| a.ndim() > 0);
    if array || ob.is_instance_of::<pyo3::types::PyString>() || ob.is_none() {
        return Err(type_error(name, "a real number", ob));
    }
    ob.extract::<f64>().map_err(|e| {
        if e.is_instance_of::<PyOverflowError>(ob.py()) {
            value_error(name, "a real number within the range of a float", short_repr(ob))
        } else {
            type_error(name, "a real number", ob)
        }
    })
}

/// An integer (a Python int or a numpy integer; not a bool, not a float).
fn integer(ob: &Bound<'_, PyAny>, name: &str) -> PyResult<i128> {
    if ob.is_instance_of::<pyo3::types::PyBool>() {
        return Err(type_error(name, "an integer", ob));
    }
    ob.extract::<i128>().map_err(|e| {
        if e.is_instance_of::<PyOverflowError>(ob.py()) {
            value_error(name, "an integer below 2**64", short_repr(ob))
        } else {
            type_error(name, "an integer", ob)
        }
    })
}

/// A non-negative integer below 2**64 (seeds, indices).
pub fn count(ob: &Bound<'_, PyAny>, name: &str) -> PyResult<u64> {
    let v = integer(ob, name)?;
    u64::try_from(v).map_err(|_| value_error(name, "a non-negative integer below 2**64", v))
}

/// An integer of at least 1 (nodes, neighbours, walks).
pub fn positive_count(ob: &Bound<'_, PyAny>, name: &str) -> PyResult<usize> {
    let v = integer(ob, name)?;
    match usize::try_from(v) {
        Ok(n) if n >= 1 => Ok(n),
        _ => Err(value_error(name, "a positive integer", v)),
    }
}

/// One of a crate's serde enums by its scene-file name (`"astar"`, `"random-walk"`, ...).
pub fn choice<T: DeserializeOwned>(value: &str, name: &str) -> PyResult<T> {
    serde_json::from_value(serde_json::Value::String(value.to_string()))
        .map_err(|e| PyValueError::new_err(format!("{name}: {e}, got {value:?}")))
}

/// [`choice`] of `value`, or `default` when it is not given (the Rust default: the binding
/// writes no default of its own).
pub fn choice_or<T: DeserializeOwned>(value: Option<&str>, name: &str, default: T) -> PyResult<T> {
    value.map_or(Ok(default), |v| choice(v, name))
}

/// A path (`str` or `os.PathLike`).
pub fn path(ob: &Bound<'_, PyAny>, name: &str) -> PyResult<std::path::PathBuf> {
    ob.extract::<std::path::PathBuf>().map_err(|_| type_error(name, "a path (str or os.PathLike)", ob))
}

/// A configuration.
pub fn joint(p: [f64; 2]) -> JointPos {
    JointPos::new(p[0], p[1])
}

/// A workspace point.
pub fn point(p: [f64; 2]) -> Point2 {
    Point2::new(p[0], p[1])
}

/// `(2,)` float array.
pub fn array_pair<'py>(py: Python<'py>, p: [f64; 2]) -> Bound<'py, PyArray1<f64>> {
    Array1::from(p.to_vec()).into_pyarray(py)
}

/// `(n, 2)` float array from rows.
pub fn array_pairs<'py>(py: Python<'py>, rows: &[[f64; 2]]) -> Bound<'py, PyArray2<f64>> {
    let mut a = Array2::<f64>::zeros((rows.len(), 2));
    for (mut r, p) in a.rows_mut().into_iter().zip(rows) {
        r[0] = p[0];
        r[1] = p[1];
    }
    a.into_pyarray(py)
}

/// `(n, 2)` float array of configurations.
pub fn array_joints<'py>(py: Python<'py>, qs: &[JointPos]) -> Bound<'py, PyArray2<f64>> {
    let rows: Vec<[f64; 2]> = qs.iter().map(|q| q.to_array()).collect();
    array_pairs(py, &rows)
}

/// `(2, 2)` float array of a matrix.
pub fn array_matrix<'py>(py: Python<'py>, m: &twolink_kin::Matrix2) -> Bound<'py, PyArray2<f64>> {
    array_pairs(py, &[[m[(0, 0)], m[(0, 1)]], [m[(1, 0)], m[(1, 1)]]])
}

/// Pairs out in the shape they came in: `(2,)` for one, `(n, 2)` for many.
pub fn pairs_out<'py>(py: Python<'py>, shape: &Pairs, out: &[[f64; 2]]) -> Bound<'py, PyAny> {
    match shape {
        Pairs::One(_) => array_pair(py, out[0]).into_any(),
        Pairs::Many(_) => array_pairs(py, out).into_any(),
    }
}

/// Booleans out: a Python `bool` for one pair, a `bool` array `(n,)` for many.
pub fn bools_out<'py>(py: Python<'py>, shape: &Pairs, out: Vec<bool>) -> PyResult<Bound<'py, PyAny>> {
    Ok(match shape {
        Pairs::One(_) => pyo3::types::PyBool::new(py, out[0]).to_owned().into_any(),
        Pairs::Many(_) => PyArray1::from_vec(py, out).into_any(),
    })
}

/// A dict from `key => value` pairs: `py_dict!(py, "u" => out.u, "saturated" => out.saturated)`.
macro_rules! py_dict {
    ($py:expr, $($key:literal => $value:expr),+ $(,)?) => {{
        let d = pyo3::types::PyDict::new($py);
        $(pyo3::types::PyDictMethods::set_item(&d, $key, $value)?;)+
        d
    }};
}
pub(crate) use py_dict;

/// A JSON value (a serde-serialised crate struct) as Python objects: objects → dicts, arrays →
/// lists, numbers → int/float, null → None.
pub fn json_to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use serde_json::Value as V;
    Ok(match v {
        V::Null => py.None().into_bound(py),
        V::Bool(b) => pyo3::types::PyBool::new(py, *b).to_owned().into_any(),
        V::Number(n) => match (n.as_u64(), n.as_i64()) {
            (Some(u), _) => u.into_pyobject(py)?.into_any(),
            (None, Some(i)) => i.into_pyobject(py)?.into_any(),
            _ => n.as_f64().unwrap_or(f64::NAN).into_pyobject(py)?.into_any(),
        },
        V::String(s) => s.into_pyobject(py)?.into_any(),
        V::Array(a) => {
            let list = PyList::empty(py);
            for x in a {
                list.append(json_to_py(py, x)?)?;
            }
            list.into_any()
        }
        V::Object(o) => {
            let d = PyDict::new(py);
            for (k, x) in o {
                d.set_item(k, json_to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// A serde-serialisable value as Python objects (see [`json_to_py`]).
pub fn to_py<'py, T: serde::Serialize>(py: Python<'py>, value: &T) -> PyResult<Bound<'py, PyAny>> {
    let v = serde_json::to_value(value).map_err(|e| PyValueError::new_err(e.to_string()))?;
    json_to_py(py, &v)
}
