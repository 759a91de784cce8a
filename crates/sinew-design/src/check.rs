//! Problems found while compiling a study file, each with the file and line of the element.

use crate::device::Param;
use crate::search::Variable;
use crate::spec::Value;
use sinew_model::{BodyId, Model};
use std::path::Path;
use toml::Spanned;

/// Collects `file:line: message` problems of one study file.
pub(crate) struct Checker<'a> {
    /// Where the text came from (a file path, or a name for text given directly).
    pub origin: &'a Path,
    /// The study text.
    pub text: &'a str,
    /// Problems so far.
    pub problems: Vec<String>,
}

impl Checker<'_> {
    /// 1-based line of a byte offset.
    pub fn line_of(&self, offset: usize) -> usize {
        self.text[..offset.min(self.text.len())].matches('\n').count() + 1
    }

    /// Records a problem at the element `s`.
    pub fn at<T>(&mut self, s: &Spanned<T>, msg: impl AsRef<str>) {
        self.at_span(s.span(), msg);
    }

    /// Records a problem at a byte span.
    pub fn at_span(&mut self, span: std::ops::Range<usize>, msg: impl AsRef<str>) {
        let l = self.line_of(span.start);
        self.problems.push(format!("{}:{}: {}", self.origin.display(), l, msg.as_ref()));
    }

    /// Records a problem of the whole file (no line).
    pub fn file(&mut self, msg: impl AsRef<str>) {
        self.problems.push(format!("{}: {}", self.origin.display(), msg.as_ref()));
    }
}

/// What a device's compile step sees: the checker, the final model and the design variables.
pub struct DeviceCx<'a, 'c> {
    pub(crate) ck: &'a mut Checker<'c>,
    /// The study's model (locks, loads and study wraps applied).
    pub model: &'a Model,
    /// The design variables, in study order.
    pub vars: &'a [Variable],
}

impl DeviceCx<'_, '_> {
    /// Records a problem at element `s` of device `device`.
    pub fn problem<T>(&mut self, s: &Spanned<T>, device: &str, msg: impl AsRef<str>) {
        self.ck.at(s, format!("device '{device}': {}", msg.as_ref()));
    }

    /// Resolves a value: a finite literal, or `"$name"` of a defined variable (its index). With
    /// `min_exclusive`, the value must exceed it over the variable's whole range.
    pub fn param<T>(&mut self, at: &Spanned<T>, device: &str, what: &str, v: &Value, min_exclusive: Option<f64>) -> Option<Param> {
        let (param, lo) = match v {
            Value::Number(n) if !n.is_finite() => {
                self.problem(at, device, format!("`{what}` must be a finite number, got {n}"));
                return None;
            }
            Value::Number(n) => (Param::Const(*n), *n),
            Value::Var(s) => match s.strip_prefix('$').and_then(|n| self.vars.iter().position(|v| v.name == n)) {
                Some(i) => (Param::Var(i), self.vars[i].lower),
                None => {
                    self.problem(at, device, format!("`{what}` refers to an undefined variable \"{s}\" (write \"$name\" for a [[variable]] `name`)"));
                    return None;
                }
            },
        };
        if let Some(m) = min_exclusive {
            if lo.is_nan() || lo <= m {
                self.problem(at, device, format!("`{what}` must be > {m} over its whole range, lowest value is {lo}"));
                return None;
            }
        }
        Some(param)
    }

    /// Resolves an optional value, `default` when absent.
    pub fn param_or<T>(&mut self, at: &Spanned<T>, device: &str, what: &str, v: &Option<Value>, default: f64, min_exclusive: Option<f64>) -> Option<Param> {
        match v {
            None => Some(Param::Const(default)),
            Some(v) => self.param(at, device, what, v, min_exclusive),
        }
    }

    /// Resolves three values (a location or direction).
    pub fn vec3<T>(&mut self, at: &Spanned<T>, device: &str, what: &str, v: &[Value; 3]) -> Option<[Param; 3]> {
        let p = [self.param(at, device, what, &v[0], None), self.param(at, device, what, &v[1], None), self.param(at, device, what, &v[2], None)];
        Some([p[0]?, p[1]?, p[2]?])
    }

    /// Resolves a body name.
    pub fn body(&mut self, name: &Spanned<String>, device: &str) -> Option<BodyId> {
        let b = self.model.body_id(name.get_ref());
        if b.is_none() {
            self.problem(name, device, format!("the model has no body '{}'", name.get_ref()));
        }
        b
    }

    /// Checks a `[[x, y], ...]` table: >= 2 finite rows with strictly ascending x.
    pub fn table<T>(&mut self, at: &Spanned<T>, device: &str, what: &str, t: &[[f64; 2]]) -> bool {
        let ok = t.len() >= 2 && t.iter().flatten().all(|v| v.is_finite()) && t.windows(2).all(|w| w[1][0] > w[0][0]);
        if !ok {
            self.problem(at, device, format!("`{what}` needs >= 2 rows of finite numbers with ascending x"));
        }
        ok
    }
}
