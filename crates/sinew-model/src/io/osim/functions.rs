//! Parsing of OpenSim `Function` elements into [`Function`].

use super::xml::{child, elements, err, numbers, prop_f64_or, XResult};
use crate::math::function::Function;
use roxmltree::Node;

/// Parses a function object element (`<SimmSpline>`, `<LinearFunction>`, ...).
pub fn parse_function(node: Node) -> XResult<Function> {
    let tag = node.tag_name().name();
    let f = match tag {
        "Constant" => Function::Constant(prop_f64_or(node, "value", 0.0)?),
        "LinearFunction" => {
            let c = match child(node, "coefficients") {
                Some(c) => numbers(c)?,
                None => vec![1.0, 0.0],
            };
            if c.len() < 2 {
                return Err(err(node, "LinearFunction needs at least 2 coefficients"));
            }
            Function::Linear(c)
        }
        "PolynomialFunction" => {
            let c = match child(node, "coefficients") {
                Some(c) => numbers(c)?,
                None => vec![1.0, 0.0],
            };
            if c.is_empty() {
                return Err(err(node, "PolynomialFunction has no coefficients"));
            }
            Function::Polynomial(c)
        }
        "MultiplierFunction" => {
            let scale = prop_f64_or(node, "scale", 1.0)?;
            let inner_node = child(node, "function")
                .and_then(|w| elements(w).next())
                .ok_or_else(|| err(node, "MultiplierFunction has no <function>"))?;
            Function::Multiplier { scale, inner: Box::new(parse_function(inner_node)?) }
        }
        "PiecewiseLinearFunction" | "SimmSpline" | "NaturalCubicSpline" | "natCubicSpline" => {
            let x = child(node, "x").map(numbers).transpose()?.unwrap_or_default();
            let y = child(node, "y").map(numbers).transpose()?.unwrap_or_default();
            let r = if tag == "PiecewiseLinearFunction" {
                Function::piecewise_linear(x, y)
            } else {
                Function::simm_spline(x, y)
            };
            r.map_err(|e| err(node, e.to_string()))?
        }
        other => {
            return Err(err(
                node,
                format!("function type '{other}' is not supported (supported: Constant, LinearFunction, PolynomialFunction, MultiplierFunction, PiecewiseLinearFunction, SimmSpline, NaturalCubicSpline)"),
            ))
        }
    };
    Ok(f)
}

/// Parses the one-object function property `prop` of `node`, if present.
pub fn function_prop(node: Node, prop: &str) -> XResult<Option<Function>> {
    match super::xml::object_prop(node, prop) {
        Some(f) => parse_function(f).map(Some),
        None => Ok(None),
    }
}
