//! `tangent cases`: the shipped cases, whose names stand for a case file wherever one is
//! asked for.

use tangent::scene::shipped::SHIPPED;

pub fn main() {
    let width = SHIPPED.iter().map(|c| c.name.len()).max().unwrap_or(0);
    for c in SHIPPED {
        println!("{:width$}  {}", c.name, c.description());
    }
}
