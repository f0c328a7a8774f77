//! What `--signals` picks: panels by name (`force`, `position`, `estimates`, `task`) or
//! single signals by their log names (`f_e_n`, `x_hat_m`, …; `band` for f_d's band).

use crate::cycle::Cycle;

/// One drawable signal; each belongs to one panel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Signal {
    FE,
    FD,
    Band,
    FHat,
    X,
    XC,
    XD,
    XHat,
    KHat,
    /// x̂_e on a panel of its own scale (the estimates' panel).
    XHatEstimate,
    TaskMap,
}

/// The panels, top to bottom.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Group {
    Force,
    Position,
    Stiffness,
    Surface,
    Task,
}

impl Signal {
    pub const ALL: [Signal; 11] = [
        Signal::FE,
        Signal::FD,
        Signal::Band,
        Signal::FHat,
        Signal::X,
        Signal::XC,
        Signal::XD,
        Signal::XHat,
        Signal::KHat,
        Signal::XHatEstimate,
        Signal::TaskMap,
    ];

    pub fn group(self) -> Group {
        match self {
            Signal::FE | Signal::FD | Signal::Band | Signal::FHat => Group::Force,
            Signal::X | Signal::XC | Signal::XD | Signal::XHat => Group::Position,
            Signal::KHat => Group::Stiffness,
            Signal::XHatEstimate => Group::Surface,
            Signal::TaskMap => Group::Task,
        }
    }

    /// The log's field (the band has none of its own: it is f_d's).
    pub fn field(self) -> &'static str {
        match self {
            Signal::FE => "f_e_n",
            Signal::FD => "f_d_n",
            Signal::Band => "band",
            Signal::FHat => "f_hat_n",
            Signal::X => "x_m",
            Signal::XC => "x_c_m",
            Signal::XD => "x_d_m",
            Signal::XHat | Signal::XHatEstimate => "x_hat_m",
            Signal::KHat => "k_hat_n_per_m",
            Signal::TaskMap => "task",
        }
    }

    /// The legend's name.
    pub fn name(self) -> &'static str {
        match self {
            Signal::FE => "f_e",
            Signal::FD => "f_d",
            Signal::Band => "f_d band",
            Signal::FHat => "f_hat_e",
            Signal::X => "x",
            Signal::XC => "x_c",
            Signal::XD => "x_d",
            Signal::XHat | Signal::XHatEstimate => "x_hat_e",
            Signal::KHat => "k_hat_e",
            Signal::TaskMap => "task",
        }
    }

    /// The value a period holds (the band: its f_d; the map: none).
    pub fn value(self, c: &Cycle) -> f64 {
        match self {
            Signal::FE => c.f_e_n,
            Signal::FD | Signal::Band => c.f_d_n,
            Signal::FHat => c.f_hat_n,
            Signal::X => c.x_m,
            Signal::XC => c.x_c_m,
            Signal::XD => c.x_d_m,
            Signal::XHat | Signal::XHatEstimate => c.x_hat_m,
            Signal::KHat => c.k_hat_n_per_m,
            Signal::TaskMap => f64::NAN,
        }
    }
}

/// The signals asked for, in panel order; `None` for the default (all with data).
pub fn parse(list: &str) -> Result<Vec<Signal>, String> {
    let mut picked: Vec<Signal> = Vec::new();
    for word in list.split(',').map(str::trim) {
        let group = |g: Group| {
            Signal::ALL
                .into_iter()
                .filter(move |s| s.group() == g)
                .collect::<Vec<_>>()
        };
        let these: Vec<Signal> = match word {
            "force" => group(Group::Force),
            "position" => group(Group::Position),
            "estimates" => [group(Group::Stiffness), group(Group::Surface)].concat(),
            "task" => vec![Signal::TaskMap],
            "" => return Err(format!("--signals {list:?}: an empty name")),
            // x_hat_m alone: the position panel's.
            w => match Signal::ALL
                .into_iter()
                .filter(|s| *s != Signal::XHatEstimate && *s != Signal::TaskMap)
                .find(|s| s.field() == w)
            {
                Some(s) => vec![s],
                None => {
                    return Err(format!(
                        "--signals {list:?}: unknown {word:?}; expected force, position, estimates, task \
                         or a signal: f_e_n, f_d_n, band, f_hat_n, x_m, x_c_m, x_d_m, x_hat_m, k_hat_n_per_m"
                    ))
                }
            },
        };
        for s in these {
            if !picked.contains(&s) {
                picked.push(s);
            }
        }
    }
    picked.sort_by_key(|s| Signal::ALL.iter().position(|a| a == s));
    Ok(picked)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn groups_and_names() {
        assert_eq!(
            parse("force"),
            Ok(vec![Signal::FE, Signal::FD, Signal::Band, Signal::FHat])
        );
        assert_eq!(parse("x_m, f_e_n"), Ok(vec![Signal::FE, Signal::X]));
        assert_eq!(parse("estimates"), Ok(vec![Signal::KHat, Signal::XHatEstimate]));
        assert_eq!(parse("x_hat_m"), Ok(vec![Signal::XHat]));
        assert_eq!(parse("task,force,f_e_n").map(|v| v.len()), Ok(5));
        for bad in ["", "forces", "f_e", "force,,x_m", "task_map"] {
            assert!(parse(bad).is_err(), "{bad}");
        }
    }
}
