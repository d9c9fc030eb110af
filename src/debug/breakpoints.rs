//! Breakpoints: where they are asked for, the line they are moved to (the
//! first line with a statement at or after the one asked for), their
//! conditions and hit conditions, and how often they were reached.

use std::collections::BTreeMap;

use crate::source::FileId;

use super::lines::CodeLines;

/// One breakpoint.
#[derive(Clone, Debug)]
pub struct Breakpoint {
    pub id: u32,
    pub file: FileId,
    /// The line asked for.
    pub asked: u32,
    /// The line it stops at (`None`: no statement at or after `asked`).
    pub line: Option<u32>,
    /// Stop only when this expression is true there.
    pub condition: Option<String>,
    /// Stop only when the number of times it was reached (with its
    /// condition true) satisfies this: `N` (the N-th time), `>= N`, `> N`,
    /// `== N`, `< N`, `<= N`, `% N` (every N-th time).
    pub hits: Option<HitCondition>,
    /// Times reached with its condition true.
    pub count: u64,
}

impl Breakpoint {
    /// What the front ends say about where it is: `None` when it is where
    /// it was asked for.
    pub fn message(&self) -> Option<String> {
        match self.line {
            None => Some(format!("line {} and the lines after it have no code", self.asked)),
            Some(l) if l != self.asked => Some(format!(
                "moved from line {} to line {l}: line {} has no code",
                self.asked, self.asked
            )),
            Some(_) => None,
        }
    }
}

/// A hit condition.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HitCondition {
    Eq(u64),
    Ge(u64),
    Gt(u64),
    Lt(u64),
    Le(u64),
    Every(u64),
}

impl HitCondition {
    /// `3`, `>= 3`, `> 3`, `== 3`, `< 3`, `<= 3`, `% 3`.
    pub fn parse(text: &str) -> Result<HitCondition, String> {
        let t = text.trim();
        let (op, rest) = ["==", ">=", "<=", ">", "<", "%", "="]
            .iter()
            .find_map(|op| t.strip_prefix(op).map(|r| (*op, r)))
            .unwrap_or(("==", t));
        let n: u64 = rest
            .trim()
            .parse()
            .map_err(|_| format!("`{t}` is not a hit count: write N, >= N, > N, == N, < N, <= N or % N"))?;
        Ok(match op {
            ">=" => HitCondition::Ge(n),
            ">" => HitCondition::Gt(n),
            "<" => HitCondition::Lt(n),
            "<=" => HitCondition::Le(n),
            "%" if n == 0 => return Err("`% 0` is not a hit count".to_string()),
            "%" => HitCondition::Every(n),
            _ => HitCondition::Eq(n),
        })
    }

    /// Whether the `count`-th time reached stops.
    pub fn holds(self, count: u64) -> bool {
        match self {
            HitCondition::Eq(n) => count == n,
            HitCondition::Ge(n) => count >= n,
            HitCondition::Gt(n) => count > n,
            HitCondition::Lt(n) => count < n,
            HitCondition::Le(n) => count <= n,
            HitCondition::Every(n) => count.is_multiple_of(n),
        }
    }
}

/// What a front end asks for: a line, with a condition and a hit
/// condition.
#[derive(Clone, Debug, Default)]
pub struct Wanted {
    pub line: u32,
    pub condition: Option<String>,
    pub hits: Option<String>,
}

/// Every breakpoint, by id.
#[derive(Default)]
pub struct Breakpoints {
    all: BTreeMap<u32, Breakpoint>,
    next: u32,
}

impl Breakpoints {
    pub fn is_empty(&self) -> bool {
        self.all.is_empty()
    }

    /// Adds one; an error for a hit condition that does not read.
    pub fn add(&mut self, file: FileId, wanted: &Wanted, lines: &CodeLines) -> Result<Breakpoint, String> {
        let hits = wanted.hits.as_deref().map(HitCondition::parse).transpose()?;
        self.next += 1;
        let bp = Breakpoint {
            id: self.next,
            file,
            asked: wanted.line,
            line: lines.at_or_after(file, wanted.line),
            condition: wanted.condition.clone().filter(|c| !c.trim().is_empty()),
            hits,
            count: 0,
        };
        self.all.insert(bp.id, bp.clone());
        Ok(bp)
    }

    /// Replaces the breakpoints of `file` (what an editor sends); one
    /// result per line asked for.
    pub fn set_file(
        &mut self,
        file: FileId,
        wanted: &[Wanted],
        lines: &CodeLines,
    ) -> Vec<Result<Breakpoint, String>> {
        self.all.retain(|_, b| b.file != file);
        wanted.iter().map(|w| self.add(file, w, lines)).collect()
    }

    /// Removes one; false when there is none with that id.
    pub fn delete(&mut self, id: u32) -> bool {
        self.all.remove(&id).is_some()
    }

    pub fn clear(&mut self) {
        self.all.clear();
    }

    pub fn list(&self) -> impl Iterator<Item = &Breakpoint> {
        self.all.values()
    }

    /// The breakpoints that stop at `line` of `file`.
    pub fn at(&self, file: FileId, line: u32) -> Vec<u32> {
        self.all
            .values()
            .filter(|b| b.file == file && b.line == Some(line))
            .map(|b| b.id)
            .collect()
    }

    pub fn get_mut(&mut self, id: u32) -> Option<&mut Breakpoint> {
        self.all.get_mut(&id)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hit_conditions_read_and_count() {
        assert_eq!(HitCondition::parse("3"), Ok(HitCondition::Eq(3)));
        assert_eq!(HitCondition::parse(" >= 2 "), Ok(HitCondition::Ge(2)));
        assert_eq!(HitCondition::parse("%2"), Ok(HitCondition::Every(2)));
        assert!(HitCondition::parse("% 0").is_err());
        assert!(HitCondition::parse("often").is_err());
        let every2: Vec<u64> = (1..=6).filter(|&n| HitCondition::Every(2).holds(n)).collect();
        assert_eq!(every2, [2, 4, 6]);
        assert!(HitCondition::Eq(3).holds(3) && !HitCondition::Eq(3).holds(4));
        assert!(HitCondition::Gt(1).holds(2) && !HitCondition::Gt(1).holds(1));
    }
}
