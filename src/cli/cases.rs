//! `tangent cases`: the shipped cases, whose names stand for a case file wherever one is
//! asked for.

use std::io::Write;
use tangent::scene::shipped::SHIPPED;

pub fn main() -> std::io::Result<()> {
    let width = SHIPPED.iter().map(|c| c.name.len()).max().unwrap_or(0);
    let mut list = String::new();
    for c in SHIPPED {
        list += &format!("{:width$}  {}\n", c.name, c.description());
    }
    // A reader that stops early (`tangent cases | head`) is not an error.
    match std::io::stdout().write_all(list.as_bytes()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        other => other,
    }
}
