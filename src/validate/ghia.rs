//! Ghia, Ghia & Shin (1982) lid-driven cavity centre lines (J. Comput. Phys. 48:387-411),
//! shipped in `data/reference/` so a run needs nothing outside the repository.

/// Which centre-line profile.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Profile {
    /// u / U along the vertical centre line x = L/2, against y / L.
    U,
    /// v / U along the horizontal centre line y = L/2, against x / L.
    V,
}

fn text(re: u32, profile: Profile) -> Option<&'static str> {
    Some(match (re, profile) {
        (100, Profile::U) => include_str!("../../data/reference/ghia1982_u_centerline_re100.csv"),
        (100, Profile::V) => include_str!("../../data/reference/ghia1982_v_centerline_re100.csv"),
        (1000, Profile::U) => include_str!("../../data/reference/ghia1982_u_centerline_re1000.csv"),
        (1000, Profile::V) => include_str!("../../data/reference/ghia1982_v_centerline_re1000.csv"),
        _ => return None,
    })
}

/// (coordinate, value) pairs, both normalised by L and U, in file order.
pub fn table(re: u32, profile: Profile) -> Option<Vec<(f64, f64)>> {
    let rows = text(re, profile)?
        .lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .filter_map(|l| {
            let (a, b) = l.split_once(',')?;
            Some((a.trim().parse().ok()?, b.trim().parse().ok()?))
        })
        .collect();
    Some(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_load() {
        for re in [100, 1000] {
            for p in [Profile::U, Profile::V] {
                let t = table(re, p).unwrap();
                assert_eq!(t.len(), 17);
                assert!(t.iter().any(|r| r.0 == 0.5));
            }
        }
        assert!(table(400, Profile::U).is_none());
    }
}
