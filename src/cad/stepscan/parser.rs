//! The entity-instance parser of the DATA and HEADER sections: records, parameters and
//! lists into ruststep's AST, bounded in depth, with the byte where it failed.

use super::MAX_DEPTH;
use ruststep::ast::{EntityInstance, Name, Parameter as Param, Record, SubSuperRecord};

/// Skip white space and `/* comments */` from `at`.
pub(super) fn skip_blank(b: &[u8], mut at: usize) -> usize {
    loop {
        while at < b.len() && b[at].is_ascii_whitespace() {
            at += 1;
        }
        if b[at..].starts_with(b"/*") {
            at = match find(b, b"*/", at + 2) {
                Some(k) => k + 2,
                None => b.len(),
            };
        } else {
            return at;
        }
    }
}

pub(super) fn find(b: &[u8], pat: &[u8], from: usize) -> Option<usize> {
    b.get(from..)?
        .windows(pat.len())
        .position(|w| w == pat)
        .map(|k| from + k)
}

/// The byte after the string literal opening at `at` ('' is a quote inside).
pub(super) fn skip_string(b: &[u8], at: usize) -> Option<usize> {
    let mut k = at + 1;
    while k < b.len() {
        if b[k] == b'\'' {
            if b.get(k + 1) == Some(&b'\'') {
                k += 2;
                continue;
            }
            return Some(k + 1);
        }
        k += 1;
    }
    None
}

/// The records of an entity instance: one, or several side by side for a complex entity.
pub(super) fn records(inst: &EntityInstance) -> &[Record] {
    match inst {
        EntityInstance::Simple { record, .. } => std::slice::from_ref(record),
        EntityInstance::Complex { subsuper, .. } => &subsuper.0,
    }
}

pub(crate) fn id_of(inst: &EntityInstance) -> u64 {
    match inst {
        EntityInstance::Simple { id, .. } | EntityInstance::Complex { id, .. } => *id,
    }
}

/// Why an instance cannot be read; `fatal` when the file cannot be read past it.
pub(super) struct Bad {
    pub(super) at: usize,
    pub(super) what: String,
    pub(super) fatal: bool,
}

pub(super) struct Parser<'a> {
    pub(super) b: &'a [u8],
    pub(super) at: usize,
    pub(super) depth: usize,
}

impl Parser<'_> {
    pub(super) fn bad<T>(&self, what: impl Into<String>) -> Result<T, Bad> {
        Err(Bad {
            at: self.at,
            what: what.into(),
            fatal: false,
        })
    }

    pub(super) fn peek(&mut self) -> Option<u8> {
        self.at = skip_blank(self.b, self.at);
        self.b.get(self.at).copied()
    }

    pub(super) fn expect(&mut self, c: u8) -> Result<(), Bad> {
        match self.peek() {
            Some(x) if x == c => {
                self.at += 1;
                Ok(())
            }
            Some(x) => self.bad(format!("expected '{}', found '{}'", c as char, x as char)),
            None => self.bad(format!(
                "expected '{}', found the end of the file",
                c as char
            )),
        }
    }

    pub(super) fn digits(&mut self) -> &str {
        let s = self.at;
        while self.at < self.b.len() && self.b[self.at].is_ascii_digit() {
            self.at += 1;
        }
        std::str::from_utf8(&self.b[s..self.at]).unwrap_or("")
    }

    pub(super) fn instance(&mut self) -> Result<EntityInstance, Bad> {
        self.expect(b'#')?;
        let at = self.at;
        let digits = self.digits().to_string();
        if digits.is_empty() {
            return self.bad("expected an entity id after '#'");
        }
        let id = match digits.parse::<i64>() {
            Ok(v) => v as u64,
            Err(_) => {
                return Err(Bad {
                    at,
                    what: format!("entity id #{digits} is beyond 2^63"),
                    fatal: true,
                })
            }
        };
        self.expect(b'=')?;
        let inst = if self.peek() == Some(b'(') {
            // a complex entity: records side by side in parentheses
            self.at += 1;
            let mut records = vec![];
            while self.peek() != Some(b')') {
                if self.peek().is_none() {
                    return self.bad("expected ')' to close the complex entity");
                }
                records.push(self.record()?);
            }
            self.at += 1;
            EntityInstance::Complex {
                id,
                subsuper: SubSuperRecord(records),
            }
        } else {
            EntityInstance::Simple {
                id,
                record: self.record()?,
            }
        };
        self.expect(b';')?;
        Ok(inst)
    }

    pub(super) fn keyword(&mut self) -> Result<String, Bad> {
        self.peek();
        let s = self.at;
        while self.at < self.b.len()
            && (self.b[self.at].is_ascii_alphanumeric() || self.b[self.at] == b'_')
        {
            self.at += 1;
        }
        if s == self.at || !self.b[s].is_ascii_alphabetic() {
            return self.bad("expected an entity name");
        }
        Ok(String::from_utf8_lossy(&self.b[s..self.at]).to_ascii_uppercase())
    }

    pub(super) fn record(&mut self) -> Result<Record, Bad> {
        let name = self.keyword()?;
        let parameter = Param::List(self.list()?);
        Ok(Record { name, parameter })
    }

    /// `( param, param, ... )`
    pub(super) fn list(&mut self) -> Result<Vec<Param>, Bad> {
        self.expect(b'(')?;
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return self.bad(format!("lists nested more than {MAX_DEPTH} deep"));
        }
        let mut out = vec![];
        if self.peek() == Some(b')') {
            self.at += 1;
            self.depth -= 1;
            return Ok(out);
        }
        loop {
            out.push(self.param()?);
            match self.peek() {
                Some(b',') => self.at += 1,
                Some(b')') => {
                    self.at += 1;
                    self.depth -= 1;
                    // kept as long as the file is: no room for more
                    out.shrink_to_fit();
                    return Ok(out);
                }
                Some(c) => return self.bad(format!("expected ',' or ')', found '{}'", c as char)),
                None => return self.bad("expected ',' or ')', found the end of the file"),
            }
        }
    }

    pub(super) fn param(&mut self) -> Result<Param, Bad> {
        match self.peek() {
            Some(b'$') => {
                self.at += 1;
                Ok(Param::NotProvided)
            }
            Some(b'*') => {
                self.at += 1;
                Ok(Param::Omitted)
            }
            Some(b'(') => self.list().map(Param::List),
            Some(b'\'') => match skip_string(self.b, self.at) {
                Some(k) => {
                    // the text between the quotes, a doubled quote one quote
                    let inner = String::from_utf8_lossy(&self.b[self.at + 1..k - 1]);
                    self.at = k;
                    Ok(Param::String(inner.replace("''", "'")))
                }
                None => self.bad("a string that is never closed"),
            },
            Some(b'"') => match find(self.b, b"\"", self.at + 1) {
                Some(k) => {
                    let inner = String::from_utf8_lossy(&self.b[self.at + 1..k]).into_owned();
                    self.at = k + 1;
                    Ok(Param::String(inner))
                }
                None => self.bad("binary data that is never closed"),
            },
            Some(b'.') => {
                let s = self.at;
                self.at += 1;
                let n = self.b[self.at..]
                    .iter()
                    .take_while(|c| c.is_ascii_alphanumeric() || **c == b'_')
                    .count();
                self.at += n;
                if n > 0 && self.b.get(self.at) == Some(&b'.') {
                    self.at += 1;
                    let name = String::from_utf8_lossy(&self.b[s + 1..s + 1 + n]);
                    return Ok(Param::Enumeration(name.to_ascii_uppercase()));
                }
                if self.b.get(s + 1).is_some_and(|c| c.is_ascii_digit()) {
                    self.at = s;
                    return self.number();
                }
                self.at = s;
                self.bad("expected an enumeration like .T.")
            }
            Some(b'#') => {
                self.at += 1;
                let d = self.digits().to_string();
                if d.is_empty() {
                    return self.bad("expected an entity id after '#'");
                }
                match d.parse::<i64>() {
                    Ok(id) => Ok(Param::Ref(Name::Entity(id as u64))),
                    Err(_) => self.bad(format!("reference #{d} is beyond 2^63")),
                }
            }
            Some(c) if c == b'+' || c == b'-' || c.is_ascii_digit() => self.number(),
            Some(c) if c.is_ascii_alphabetic() => {
                // a typed parameter: NAME(param)
                let keyword = self.keyword()?;
                let mut inner = self.list()?;
                if inner.len() != 1 {
                    return self.bad("a typed parameter takes one value");
                }
                Ok(Param::Typed {
                    keyword,
                    parameter: Box::new(inner.remove(0)),
                })
            }
            Some(c) => self.bad(format!("unexpected '{}'", c as char)),
            None => self.bad("the file ends inside an entity"),
        }
    }

    /// An integer (which must fit in 64 bits) or a real (which must be finite).
    pub(super) fn number(&mut self) -> Result<Param, Bad> {
        let s = self.at;
        if matches!(self.b.get(self.at), Some(b'+') | Some(b'-')) {
            self.at += 1;
        }
        let b = self.b;
        let mut k = self.at;
        while k < b.len() && (b[k].is_ascii_digit() || b[k] == b'.') {
            k += 1;
        }
        let mut real = b[self.at..k].contains(&b'.');
        if k < b.len() && (b[k] == b'E' || b[k] == b'e') {
            real = true;
            k += 1;
            if matches!(b.get(k), Some(b'+') | Some(b'-')) {
                k += 1;
            }
            while k < b.len() && b[k].is_ascii_digit() {
                k += 1;
            }
        }
        self.at = k;
        let lit = std::str::from_utf8(&b[s..k]).unwrap_or("");
        if real {
            match lit.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(Param::Real(v)),
                Ok(_) => Err(Bad {
                    at: s,
                    what: format!("the real {lit} is out of range"),
                    fatal: false,
                }),
                Err(_) => Err(Bad {
                    at: s,
                    what: format!("'{lit}' is not a number"),
                    fatal: false,
                }),
            }
        } else {
            lit.parse::<i64>().map(Param::Integer).map_err(|_| Bad {
                at: s,
                what: format!("the integer {lit} does not fit in 64 bits"),
                fatal: false,
            })
        }
    }
}
