//! Arithmetic expressions in OpenSim's Lepton syntax (`ExpressionBasedCoordinateForce`,
//! `ExpressionBasedBushingForce`): numbers, named variables, `+ - * / ^`, unary minus,
//! parentheses and Lepton's functions (`sqrt exp log sin cos sec csc tan cot asin acos atan
//! sinh cosh tanh erf erfc step delta square cube recip abs floor ceil` of one argument,
//! `atan2 min max` of two, `select` of three). Parsed once; evaluated allocation-free.

/// A parse error: what is wrong and the byte offset in the expression.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("at character {character}: {message}", character = .offset + 1)]
pub struct ExpressionError {
    /// Byte offset of the problem in the expression text.
    pub offset: usize,
    /// What is wrong.
    pub message: String,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Func1 {
    Sqrt,
    Exp,
    Log,
    Sin,
    Cos,
    Sec,
    Csc,
    Tan,
    Cot,
    Asin,
    Acos,
    Atan,
    Sinh,
    Cosh,
    Tanh,
    Erf,
    Erfc,
    Step,
    Delta,
    Square,
    Cube,
    Recip,
    Abs,
    Floor,
    Ceil,
    Neg,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Func2 {
    Add,
    Sub,
    Mul,
    Div,
    Pow,
    Atan2,
    Min,
    Max,
}

/// One node of the parsed expression.
#[derive(Clone, Debug, PartialEq)]
enum Node {
    Number(f64),
    Variable(usize),
    Unary(Func1, Box<Node>),
    Binary(Func2, Box<Node>, Box<Node>),
    Select(Box<Node>, Box<Node>, Box<Node>),
}

/// A parsed expression over a fixed list of variables.
#[derive(Clone, Debug, PartialEq)]
pub struct Expression {
    /// The text as given (whitespace removed, as OpenSim does).
    pub text: String,
    root: Node,
}

impl Expression {
    /// Parses `text` with the variables `variables` (their order is the order of the values
    /// passed to [`Expression::eval`]).
    pub fn parse(text: &str, variables: &[&str]) -> Result<Expression, ExpressionError> {
        let text: String = text.chars().filter(|c| !c.is_whitespace()).collect();
        let mut p = Parser { s: text.as_bytes(), i: 0, variables };
        let root = p.expr()?;
        if p.i != p.s.len() {
            return Err(p.error("unexpected character"));
        }
        Ok(Expression { text: text.clone(), root })
    }

    /// Value for the variable values `x` (in the order given to [`Expression::parse`]).
    pub fn eval(&self, x: &[f64]) -> f64 {
        eval(&self.root, x)
    }
}

/// Error function, `1 - erfc(x)`.
fn erf(x: f64) -> f64 {
    1.0 - erfc(x)
}

/// Complementary error function: the Taylor series of erf for |x| < 2, the continued
/// fraction of erfc (Lentz) beyond; near double precision.
fn erfc(x: f64) -> f64 {
    let ax = x.abs();
    let r = if ax < 2.0 {
        // erf series: 2/sqrt(pi) sum (-1)^n x^(2n+1) / (n! (2n+1))
        let mut term = ax;
        let mut sum = ax;
        let x2 = ax * ax;
        let mut n = 0.0;
        loop {
            n += 1.0;
            term *= -x2 / n;
            let add = term / (2.0 * n + 1.0);
            sum += add;
            if add.abs() < 1e-17 * sum.abs() {
                break;
            }
        }
        1.0 - sum * 2.0 / std::f64::consts::PI.sqrt()
    } else {
        // Lentz continued fraction for erfc.
        let x2 = ax * ax;
        let mut f = ax;
        let tiny = 1e-300;
        let mut c = ax;
        let mut d = 0.0;
        for k in 1..200 {
            let a = k as f64 / 2.0;
            d = ax + a * d;
            d = if d.abs() < tiny { tiny } else { d };
            c = ax + a / c;
            c = if c.abs() < tiny { tiny } else { c };
            d = 1.0 / d;
            let delta = c * d;
            f *= delta;
            if (delta - 1.0).abs() < 1e-16 {
                break;
            }
        }
        (-x2).exp() / (f * std::f64::consts::PI.sqrt())
    };
    if x < 0.0 {
        2.0 - r
    } else {
        r
    }
}

fn eval(n: &Node, x: &[f64]) -> f64 {
    match n {
        Node::Number(v) => *v,
        Node::Variable(i) => x[*i],
        Node::Unary(f, a) => {
            let a = eval(a, x);
            match f {
                Func1::Sqrt => a.sqrt(),
                Func1::Exp => a.exp(),
                Func1::Log => a.ln(),
                Func1::Sin => a.sin(),
                Func1::Cos => a.cos(),
                Func1::Sec => 1.0 / a.cos(),
                Func1::Csc => 1.0 / a.sin(),
                Func1::Tan => a.tan(),
                Func1::Cot => 1.0 / a.tan(),
                Func1::Asin => a.asin(),
                Func1::Acos => a.acos(),
                Func1::Atan => a.atan(),
                Func1::Sinh => a.sinh(),
                Func1::Cosh => a.cosh(),
                Func1::Tanh => a.tanh(),
                Func1::Erf => erf(a),
                Func1::Erfc => erfc(a),
                // Lepton: step(x) = 1 for x >= 0, else 0; delta(x) = 1 at x == 0, else 0.
                Func1::Step => f64::from(u8::from(a >= 0.0)),
                Func1::Delta => f64::from(u8::from(a == 0.0)),
                Func1::Square => a * a,
                Func1::Cube => a * a * a,
                Func1::Recip => 1.0 / a,
                Func1::Abs => a.abs(),
                Func1::Floor => a.floor(),
                Func1::Ceil => a.ceil(),
                Func1::Neg => -a,
            }
        }
        Node::Binary(f, a, b) => {
            let (a, b) = (eval(a, x), eval(b, x));
            match f {
                Func2::Add => a + b,
                Func2::Sub => a - b,
                Func2::Mul => a * b,
                Func2::Div => a / b,
                Func2::Pow => pow(a, b),
                Func2::Atan2 => a.atan2(b),
                Func2::Min => a.min(b),
                Func2::Max => a.max(b),
            }
        }
        // Lepton: select(x, y, z) = z if x == 0, else y.
        Node::Select(c, a, b) => {
            if eval(c, x) != 0.0 {
                eval(a, x)
            } else {
                eval(b, x)
            }
        }
    }
}

/// `a^b` with integer exponents as repeated products (as Lepton's `PowerConstant` does).
fn pow(a: f64, b: f64) -> f64 {
    if b.fract() == 0.0 && b.abs() <= 64.0 {
        a.powi(b as i32)
    } else {
        a.powf(b)
    }
}

struct Parser<'s, 'v> {
    s: &'s [u8],
    i: usize,
    variables: &'v [&'v str],
}

impl Parser<'_, '_> {
    fn error(&self, message: &str) -> ExpressionError {
        ExpressionError { offset: self.i, message: message.to_string() }
    }

    fn peek(&self) -> Option<u8> {
        self.s.get(self.i).copied()
    }

    /// expr := term (('+' | '-') term)*
    fn expr(&mut self) -> Result<Node, ExpressionError> {
        let mut a = self.term()?;
        while let Some(c @ (b'+' | b'-')) = self.peek() {
            self.i += 1;
            let b = self.term()?;
            a = Node::Binary(if c == b'+' { Func2::Add } else { Func2::Sub }, Box::new(a), Box::new(b));
        }
        Ok(a)
    }

    /// term := unary (('*' | '/') unary)*
    fn term(&mut self) -> Result<Node, ExpressionError> {
        let mut a = self.unary()?;
        while let Some(c @ (b'*' | b'/')) = self.peek() {
            self.i += 1;
            let b = self.unary()?;
            a = Node::Binary(if c == b'*' { Func2::Mul } else { Func2::Div }, Box::new(a), Box::new(b));
        }
        Ok(a)
    }

    /// unary := '-' unary | power   (so -x^2 = -(x^2), as in Lepton)
    fn unary(&mut self) -> Result<Node, ExpressionError> {
        if self.peek() == Some(b'-') {
            self.i += 1;
            let a = self.unary()?;
            return Ok(Node::Unary(Func1::Neg, Box::new(a)));
        }
        self.power()
    }

    /// power := atom ('^' unary)?   (right-associative)
    fn power(&mut self) -> Result<Node, ExpressionError> {
        let a = self.atom()?;
        if self.peek() == Some(b'^') {
            self.i += 1;
            let b = self.unary()?;
            return Ok(Node::Binary(Func2::Pow, Box::new(a), Box::new(b)));
        }
        Ok(a)
    }

    fn atom(&mut self) -> Result<Node, ExpressionError> {
        match self.peek() {
            None => Err(self.error("expression ends too early")),
            Some(b'(') => {
                self.i += 1;
                let a = self.expr()?;
                self.expect(b')')?;
                Ok(a)
            }
            Some(c) if c.is_ascii_digit() || c == b'.' => self.number(),
            Some(c) if c.is_ascii_alphabetic() || c == b'_' => {
                let start = self.i;
                while self.peek().is_some_and(|c| c.is_ascii_alphanumeric() || c == b'_') {
                    self.i += 1;
                }
                let name = std::str::from_utf8(&self.s[start..self.i]).expect("ASCII");
                if self.peek() == Some(b'(') {
                    self.i += 1;
                    let mut args = vec![self.expr()?];
                    while self.peek() == Some(b',') {
                        self.i += 1;
                        args.push(self.expr()?);
                    }
                    self.expect(b')')?;
                    return function(name, args, start);
                }
                match self.variables.iter().position(|v| *v == name) {
                    Some(k) => Ok(Node::Variable(k)),
                    None => Err(ExpressionError { offset: start, message: format!("unknown variable '{name}' (known: {})", self.variables.join(", ")) }),
                }
            }
            Some(_) => Err(self.error("unexpected character")),
        }
    }

    fn number(&mut self) -> Result<Node, ExpressionError> {
        let start = self.i;
        while self.peek().is_some_and(|c| c.is_ascii_digit() || c == b'.') {
            self.i += 1;
        }
        if matches!(self.peek(), Some(b'e' | b'E')) {
            let save = self.i;
            self.i += 1;
            if matches!(self.peek(), Some(b'+' | b'-')) {
                self.i += 1;
            }
            if self.peek().is_some_and(|c| c.is_ascii_digit()) {
                while self.peek().is_some_and(|c| c.is_ascii_digit()) {
                    self.i += 1;
                }
            } else {
                self.i = save;
            }
        }
        let t = std::str::from_utf8(&self.s[start..self.i]).expect("ASCII");
        t.parse::<f64>().map(Node::Number).map_err(|_| ExpressionError { offset: start, message: format!("'{t}' is not a number") })
    }

    fn expect(&mut self, c: u8) -> Result<(), ExpressionError> {
        if self.peek() == Some(c) {
            self.i += 1;
            Ok(())
        } else {
            Err(self.error(&format!("expected '{}'", c as char)))
        }
    }
}

/// The call `name(args)` at byte `offset`, or why it is not a Lepton function call.
fn function(name: &str, mut args: Vec<Node>, offset: usize) -> Result<Node, ExpressionError> {
    let fail = |message: String| Err(ExpressionError { offset, message });
    let f1 = match name {
        "sqrt" => Some(Func1::Sqrt),
        "exp" => Some(Func1::Exp),
        "log" => Some(Func1::Log),
        "sin" => Some(Func1::Sin),
        "cos" => Some(Func1::Cos),
        "sec" => Some(Func1::Sec),
        "csc" => Some(Func1::Csc),
        "tan" => Some(Func1::Tan),
        "cot" => Some(Func1::Cot),
        "asin" => Some(Func1::Asin),
        "acos" => Some(Func1::Acos),
        "atan" => Some(Func1::Atan),
        "sinh" => Some(Func1::Sinh),
        "cosh" => Some(Func1::Cosh),
        "tanh" => Some(Func1::Tanh),
        "erf" => Some(Func1::Erf),
        "erfc" => Some(Func1::Erfc),
        "step" => Some(Func1::Step),
        "delta" => Some(Func1::Delta),
        "square" => Some(Func1::Square),
        "cube" => Some(Func1::Cube),
        "recip" => Some(Func1::Recip),
        "abs" => Some(Func1::Abs),
        "floor" => Some(Func1::Floor),
        "ceil" => Some(Func1::Ceil),
        _ => None,
    };
    let n = args.len();
    if let Some(f) = f1 {
        return if n == 1 { Ok(Node::Unary(f, Box::new(args.remove(0)))) } else { fail(format!("{name}() takes 1 argument, got {n}")) };
    }
    let f2 = match name {
        "atan2" => Some(Func2::Atan2),
        "min" => Some(Func2::Min),
        "max" => Some(Func2::Max),
        _ => None,
    };
    if let Some(f) = f2 {
        if n != 2 {
            return fail(format!("{name}() takes 2 arguments, got {n}"));
        }
        let b = args.remove(1);
        return Ok(Node::Binary(f, Box::new(args.remove(0)), Box::new(b)));
    }
    if name == "select" {
        if n != 3 {
            return fail(format!("select() takes 3 arguments, got {n}"));
        }
        let c = args.remove(2);
        let b = args.remove(1);
        return Ok(Node::Select(Box::new(args.remove(0)), Box::new(b), Box::new(c)));
    }
    fail(format!("unknown function '{name}'"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn precedence_and_functions() {
        let e = Expression::parse("-10*q^3 + 2*sin(qdot) - 0.5*qdot*abs(q) + exp(-q^2)/(1+qdot^2)", &["q", "qdot"]).unwrap();
        let (q, v) = (0.7f64, -1.3f64);
        let want = -10.0 * q.powi(3) + 2.0 * v.sin() - 0.5 * v * q.abs() + (-(q * q)).exp() / (1.0 + v * v);
        assert!((e.eval(&[q, v]) - want).abs() < 1e-15);
        assert_eq!(Expression::parse("2^3^2", &[]).unwrap().eval(&[]), 512.0);
        assert_eq!(Expression::parse("-2^2", &[]).unwrap().eval(&[]), -4.0);
        assert_eq!(Expression::parse("1.5e-1*2E1", &[]).unwrap().eval(&[]), 3.0);
        assert_eq!(Expression::parse("select(x,2,3)+step(x)+min(1,max(x,4))", &["x"]).unwrap().eval(&[0.0]), 3.0 + 1.0 + 1.0);
        assert!((Expression::parse("erf(0.5)+erfc(2.5)", &[]).unwrap().eval(&[]) - (0.5204998778130465 + 0.000_406_952_017_444_959)).abs() < 1e-15);
    }

    #[test]
    fn errors_name_the_position() {
        let e = Expression::parse("q+w", &["q"]).unwrap_err();
        assert_eq!(e.offset, 2);
        assert!(e.message.contains("'w'"));
        assert!(Expression::parse("sin(q", &["q"]).is_err());
        let e = Expression::parse("1+atan2(q)", &["q"]).unwrap_err();
        assert_eq!(e.to_string(), "at character 3: atan2() takes 2 arguments, got 1");
    }
}
