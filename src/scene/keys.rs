//! The registry of case-file keys: for every key the parser accepts, its dotted name,
//! kind of value, unit, default, allowed range and meaning. Error messages take a key's
//! meaning from here, and `docs/cases.md` is [`render_markdown`]'s output; the test
//! `case_keys_are_documented` holds this table, the parser and the docs together.

/// What a key's value is written as.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Number,
    /// A non-negative whole number.
    Integer,
    Bool,
    Text,
    /// One of these words (a string).
    Words(&'static [&'static str]),
    /// Two numbers `[x, y]`.
    Pair,
    /// An array of pairs `[[x, y], ...]`.
    Points,
    /// An array of numbers.
    Numbers,
    /// An array of rows of numbers, one a column named here: `[[t, u, v], ...]`.
    Rows(&'static [&'static str]),
}

impl Kind {
    /// As an error message says what was expected: "expected a number".
    pub fn expected(self) -> String {
        match self {
            Kind::Number => "a number".into(),
            Kind::Integer => "a whole number".into(),
            Kind::Bool => "true or false".into(),
            Kind::Text => "a string".into(),
            Kind::Words(words) => format!("one of {}", quoted(words)),
            Kind::Pair => "two numbers [x, y]".into(),
            Kind::Points => "an array of points [[x, y], ...]".into(),
            Kind::Numbers => "an array of numbers".into(),
            Kind::Rows(_) => format!("an array of rows {}", self.written()),
        }
    }

    /// The docs' short name for the kind.
    fn written(self) -> String {
        match self {
            Kind::Number => "number".into(),
            Kind::Integer => "integer".into(),
            Kind::Bool => "true / false".into(),
            Kind::Text => "string".into(),
            Kind::Words(_) => "word".into(),
            Kind::Pair => "[x, y]".into(),
            Kind::Points => "[[x, y], ...]".into(),
            Kind::Numbers => "[t, ...]".into(),
            Kind::Rows(columns) => format!("[[{}], ...]", columns.join(", ")),
        }
    }

    /// How many numbers each row holds, for the kinds that are arrays of rows.
    pub fn width(self) -> Option<usize> {
        match self {
            Kind::Points => Some(2),
            Kind::Rows(columns) => Some(columns.len()),
            _ => None,
        }
    }
}

/// What a key is when the case leaves it out.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WhenAbsent {
    /// The case must set it (where its section is present, for optional sections).
    Required,
    /// This value, written as TOML; the test checks it against the parser's default.
    Value(&'static str),
    /// Absent from the parsed case; the scene then does what this says.
    Unset(&'static str),
}

#[derive(Clone, Copy, Debug)]
pub struct Key {
    /// Dotted, with `walls[]` for the keys of every `[[walls]]` entry.
    pub name: &'static str,
    pub kind: Kind,
    /// SI unit, or "" for a pure number.
    pub unit: &'static str,
    pub default: WhenAbsent,
    /// The values the scene accepts, as the docs write them ("" for any).
    pub range: &'static str,
    /// A noun phrase: "the dynamic viscosity mu".
    pub meaning: &'static str,
}

impl Key {
    /// "the dynamic viscosity mu, Pa s": what an error message says the key is.
    pub fn what(&self) -> String {
        if self.unit.is_empty() {
            self.meaning.to_string()
        } else {
            format!("{}, {}", self.meaning, self.unit)
        }
    }

    /// The part of the name after its table: `viscosity` for `fluid.viscosity`.
    pub fn leaf(&self) -> &'static str {
        self.name.rsplit('.').next().unwrap_or(self.name)
    }

    /// The table the key sits in: `fluid`, `walls[]`, or "" at the top level.
    pub fn table(&self) -> &'static str {
        self.name.rsplit_once('.').map_or("", |(t, _)| t)
    }
}

/// A group of keys under one heading of the docs.
#[derive(Clone, Copy, Debug)]
pub struct Section {
    /// As the case file writes its header: `[fluid]`, `[[walls]]`; "" for the top level.
    pub header: &'static str,
    pub about: &'static str,
    pub keys: &'static [Key],
}

const fn key(
    name: &'static str,
    kind: Kind,
    unit: &'static str,
    default: WhenAbsent,
    range: &'static str,
    meaning: &'static str,
) -> Key {
    Key {
        name,
        kind,
        unit,
        default,
        range,
        meaning,
    }
}

use Kind::{Bool, Integer, Number, Numbers, Pair, Points, Rows, Text, Words};
use WhenAbsent::{Required, Unset, Value};

const SIDE_CONDITIONS: &[&str] = &["no-slip", "free-slip", "zero-gradient", "periodic"];
const WALL_CONDITIONS: &[&str] = &["no-slip", "free-slip", "zero-gradient"];
const ALONG_SIDE: &str = "along the side";

pub const SECTIONS: &[Section] = &[
    Section {
        header: "",
        about: "The keys before the first table.",
        keys: &[
            key(
                "name",
                Text,
                "",
                Required,
                "",
                "the case's short name; the default output folder is `out/<name>`",
            ),
            key(
                "description",
                Text,
                "",
                Value("\"\""),
                "",
                "a line about the case, echoed into summary.json",
            ),
        ],
    },
    Section {
        header: "[fluid]",
        about: "The fluid, Newtonian and incompressible.",
        keys: &[
            key(
                "fluid.density",
                Number,
                "kg/m^3",
                Required,
                "> 0",
                "the density rho",
            ),
            key(
                "fluid.viscosity",
                Number,
                "Pa s",
                Required,
                ">= 0",
                "the dynamic viscosity mu",
            ),
            key(
                "fluid.body_force",
                Pair,
                "m/s^2",
                Value("[0.0, 0.0]"),
                "finite",
                "the body force per unit mass, gravity included; with [drive], the controller's starting value",
            ),
        ],
    },
    Section {
        header: "[[fluid_regions]]",
        about: "Optional, any number: where the fluid starts, rectangles and polygons, edges included. Without any the fluid fills the domain; with any the rest of the domain starts empty and the scene has a free surface. A region must lie inside the domain, reach into no solid and overlap no other region (touching along an edge is allowed).",
        keys: &[
            key(
                "fluid_regions[].shape",
                Words(&["rectangle", "polygon"]),
                "",
                Required,
                "",
                "the region's shape",
            ),
            key(
                "fluid_regions[].min",
                Pair,
                "m",
                Unset("required for shape = \"rectangle\""),
                "inside the domain; rectangle only",
                "the rectangle's lower-left corner",
            ),
            key(
                "fluid_regions[].max",
                Pair,
                "m",
                Unset("required for shape = \"rectangle\""),
                "> min on both axes, inside the domain; rectangle only",
                "the rectangle's upper-right corner",
            ),
            key(
                "fluid_regions[].points",
                Points,
                "m",
                Unset("required for shape = \"polygon\""),
                "at least 3, inside the domain; polygon only",
                "the polygon's corners, in order",
            ),
        ],
    },
    Section {
        header: "[drive]",
        about: "Optional: a body force along x, set every step so that the fluid's mean velocity reaches a target. Needs periodic left and right sides.",
        keys: &[
            key(
                "drive.mean_velocity",
                Number,
                "m/s",
                Required,
                "finite, not 0",
                "the target mean velocity of the fluid along x",
            ),
            key(
                "drive.response_time",
                Number,
                "s",
                Required,
                "> 0",
                "the controller's response time",
            ),
        ],
    },
    Section {
        header: "[drive.fringe]",
        about: "Optional, inside [drive]: a band across the flow where the velocity relaxes towards (mean_velocity, 0), so that a wake is damped before it comes round the periodic axis.",
        keys: &[
            key(
                "drive.fringe.start",
                Number,
                "m",
                Required,
                "inside the domain's x range, < end",
                "where the band starts along x",
            ),
            key(
                "drive.fringe.end",
                Number,
                "m",
                Required,
                "inside the domain's x range, > start",
                "where the band ends along x",
            ),
            key(
                "drive.fringe.rate",
                Number,
                "1/s",
                Required,
                "> 0",
                "the peak relaxation rate in the band",
            ),
        ],
    },
    Section {
        header: "[domain]",
        about: "The rectangle that holds the fluid.",
        keys: &[
            key(
                "domain.min",
                Pair,
                "m",
                Required,
                "finite",
                "the lower left corner",
            ),
            key(
                "domain.max",
                Pair,
                "m",
                Required,
                "> min on both axes",
                "the upper right corner",
            ),
        ],
    },
    Section {
        header: "[domain.sides]",
        about: "One inline table per side, e.g. `top = { condition = \"no-slip\", velocity = [1.0, 0.0] }`. A periodic side needs its opposite side periodic too.",
        keys: &[
            key(
                "domain.sides.bottom.condition",
                Words(SIDE_CONDITIONS),
                "",
                Required,
                "",
                "the bottom side's wall condition",
            ),
            key(
                "domain.sides.bottom.velocity",
                Pair,
                "m/s",
                Value("[0.0, 0.0]"),
                ALONG_SIDE,
                "the bottom wall's velocity",
            ),
            key(
                "domain.sides.right.condition",
                Words(SIDE_CONDITIONS),
                "",
                Required,
                "",
                "the right side's wall condition",
            ),
            key(
                "domain.sides.right.velocity",
                Pair,
                "m/s",
                Value("[0.0, 0.0]"),
                ALONG_SIDE,
                "the right wall's velocity",
            ),
            key(
                "domain.sides.top.condition",
                Words(SIDE_CONDITIONS),
                "",
                Required,
                "",
                "the top side's wall condition",
            ),
            key(
                "domain.sides.top.velocity",
                Pair,
                "m/s",
                Value("[0.0, 0.0]"),
                ALONG_SIDE,
                "the top wall's velocity",
            ),
            key(
                "domain.sides.left.condition",
                Words(SIDE_CONDITIONS),
                "",
                Required,
                "",
                "the left side's wall condition",
            ),
            key(
                "domain.sides.left.velocity",
                Pair,
                "m/s",
                Value("[0.0, 0.0]"),
                ALONG_SIDE,
                "the left wall's velocity",
            ),
        ],
    },
    Section {
        header: "[[walls]]",
        about: "Optional, any number: walls inside the domain besides its sides. Each shape takes its own keys and refuses the others'. A wall with `motion` keys moves through the fluid (the domain's sides only slide along themselves): its particles follow the law, carry its local velocity (translation plus omega x r) into the wall condition, and turn their normals as it rotates; a moving wall must start at least half a spacing from every other wall (where walls meet their particles merge, and could not move apart), and is refused otherwise; where its law later takes it is not checked.",
        keys: &[
            key(
                "walls[].shape",
                Words(&["segment", "polygon", "circle"]),
                "",
                Required,
                "",
                "the wall's shape",
            ),
            key(
                "walls[].condition",
                Words(WALL_CONDITIONS),
                "",
                Required,
                "",
                "the wall condition",
            ),
            key(
                "walls[].velocity",
                Pair,
                "m/s",
                Value("[0.0, 0.0]"),
                "[0, 0] for a no-slip circle",
                "the wall's velocity",
            ),
            key(
                "walls[].from",
                Pair,
                "m",
                Unset("required for a segment"),
                "inside the domain",
                "a segment's first end; the fluid is on its left",
            ),
            key(
                "walls[].to",
                Pair,
                "m",
                Unset("required for a segment"),
                "inside the domain, one spacing or more from `from`",
                "a segment's second end",
            ),
            key(
                "walls[].points",
                Points,
                "m",
                Unset("required for a polygon"),
                "3 or more, inside the domain",
                "a closed polygon's corners",
            ),
            key(
                "walls[].solid",
                Bool,
                "",
                Unset("true for a polygon"),
                "",
                "whether a polygon is an obstacle (true) or a container (false)",
            ),
            key(
                "walls[].center",
                Pair,
                "m",
                Unset("required for a circle"),
                "inside the domain",
                "a circle's centre",
            ),
            key(
                "walls[].radius",
                Number,
                "m",
                Unset("required for a circle"),
                "circumference >= 8 spacings",
                "a circle's radius",
            ),
            key(
                "walls[].motion.velocity",
                Pair,
                "m/s",
                Unset("no translation"),
                "one of `velocity`, `velocity_table`, `velocity_file`",
                "the wall's constant velocity through the fluid",
            ),
            key(
                "walls[].motion.velocity_table",
                Rows(&["t", "u", "v"]),
                "s, m/s, m/s",
                Unset("no translation"),
                "times increasing; linear between rows, the first and last held beyond them",
                "the wall's velocity (u, v) at times t",
            ),
            key(
                "walls[].motion.velocity_file",
                Text,
                "",
                Unset("no translation"),
                "a CSV file beside the case, rows `t, u, v` (a header line and `#` lines skipped)",
                "the wall's velocity table, from a file",
            ),
            key(
                "walls[].motion.angular_velocity",
                Number,
                "rad/s",
                Unset("no rotation"),
                "one of `angular_velocity`, `angular_velocity_table`, `angular_velocity_file`; needs `center`",
                "the wall's constant angular velocity, counter-clockwise",
            ),
            key(
                "walls[].motion.angular_velocity_table",
                Rows(&["t", "omega"]),
                "s, rad/s",
                Unset("no rotation"),
                "times increasing; linear between rows, the first and last held beyond them",
                "the wall's angular velocity (t, omega) at times t",
            ),
            key(
                "walls[].motion.angular_velocity_file",
                Text,
                "",
                Unset("no rotation"),
                "a CSV file beside the case, rows `t, omega` (a header line and `#` lines skipped)",
                "the wall's angular velocity table, from a file",
            ),
            key(
                "walls[].motion.center",
                Pair,
                "m",
                Unset("required for a rotation; else the shape's centre"),
                "",
                "the centre of rotation at t = 0, which moves with the translation (torques are taken about it)",
            ),
        ],
    },
    Section {
        header: "[resolution]",
        about: "Exactly one of `particles` and `spacing`.",
        keys: &[
            key(
                "resolution.particles",
                Integer,
                "",
                Unset("`spacing` instead"),
                ">= 2, at most 50 million particles in all",
                "the particles across the domain's shorter side, wall rows included",
            ),
            key(
                "resolution.spacing",
                Number,
                "m",
                Unset("`particles` instead"),
                "> 0, at most 50 million particles in all; periodic axes whole numbers of it",
                "the particle spacing dx",
            ),
            key(
                "resolution.perturbation",
                Number,
                "",
                Value("0.0"),
                "[0, 0.3]",
                "the largest seeded random offset of each starting fluid particle on each axis, in spacings",
            ),
            key(
                "resolution.perturbation_seed",
                Integer,
                "",
                Value("0"),
                "",
                "the seed of the perturbation's offsets",
            ),
        ],
    },
    Section {
        header: "[sph]",
        about: "The SPH discretisation.",
        keys: &[
            key(
                "sph.scheme",
                Words(&["isph", "wcsph"]),
                "",
                Value("\"isph\""),
                "",
                "how the pressure is found: a pressure Poisson equation and a projection (incompressible SPH), or continuity and the Tait equation of state (weakly compressible SPH)",
            ),
            key(
                "sph.density_diffusion",
                Number,
                "",
                Value("0.1"),
                "[0, 1] (0 turns it off)",
                "delta of the delta-SPH density diffusion in the continuity equation (wcsph)",
            ),
            key(
                "sph.sound_speed_factor",
                Number,
                "",
                Value("10.0"),
                "> 0",
                "the speed of sound c0 over scales.speed (wcsph)",
            ),
            key(
                "sph.background_pressure",
                Number,
                "Pa",
                Value("0.0"),
                ">= 0",
                "added to the Tait pressure (wcsph): the symmetric pressure force is unstable under tension, so a closed flow whose pressure falls below zero somewhere (a column under gravity: rho0 g H / 2 below its mean at the top) needs at least that much",
            ),
            key(
                "sph.kernel",
                Words(&["quintic-spline", "cubic-spline", "wendland-c2"]),
                "",
                Value("\"quintic-spline\""),
                "",
                "the smoothing kernel",
            ),
            key(
                "sph.h_over_dx",
                Number,
                "",
                Value("1.0"),
                "[0.5, 3]",
                "the smoothing length h over the spacing",
            ),
            key(
                "sph.wall_treatment",
                Words(&[
                    "mbt",
                    "single-tangent",
                    "lennard-jones",
                    "monaghan",
                    "specular",
                    "none",
                ]),
                "",
                Value("\"mbt\""),
                "",
                "how walls act on the fluid: multiple boundary tangent ghosts, or one of the rival treatments",
            ),
            key(
                "sph.shifting",
                Number,
                "",
                Value("2.0"),
                ">= 0 (0 turns shifting off)",
                "the particle shifting coefficient A (Lind et al. 2012)",
            ),
            key(
                "sph.shifting_wall_distance",
                Number,
                "spacings",
                Value("0.5"),
                "[0, 1]",
                "the least distance from a wall tangent a shift leaves a particle at",
            ),
            key(
                "sph.shifting_velocity_correction",
                Bool,
                "",
                Value("true"),
                "",
                "whether to carry the velocity to the shifted position, v += (grad v) dr",
            ),
            key(
                "sph.shifting_tensile_correction",
                Number,
                "",
                Value("0.0"),
                "[0, 1] (0 turns it off)",
                "R of the tensile correction of the shift's grad C, each pair weighed by 1 + R (W_ij / W(dx))^4 (Lind et al. 2012, who use 0.2): a pair closer than a spacing pushes harder apart, against the pairing of particles",
            ),
            key(
                "sph.density_relaxation",
                Number,
                "",
                Value("0.0"),
                "[0, 1] (0 turns it off); isph without a free surface",
                "the share of each fluid particle's density error (its Shepard sum less one) the pressure solve takes out per step, the relaxed density-invariance source of Asai et al. (2012)",
            ),
            key(
                "sph.laplacian_softening",
                Number,
                "",
                Value("0.01"),
                "(0, 0.5]",
                "eta / h in the Laplacian's 1 / (r^2 + eta^2) (Morris et al. 1997 use 0.1)",
            ),
            key(
                "sph.free_surface_threshold",
                Number,
                "",
                Value("1.5"),
                "(0, 2)",
                "the position divergence div r below which a fluid particle is on the free surface (2 in the interior); its pressure is then 0",
            ),
        ],
    },
    Section {
        header: "[time]",
        about: "How long to run and how to choose the time step.",
        keys: &[
            key(
                "time.end",
                Number,
                "s",
                Required,
                "> 0",
                "the simulated end time",
            ),
            key(
                "time.steady_tolerance",
                Number,
                "",
                Unset("run to the end time"),
                "> 0",
                "stop once the kinetic energy changes by less than this fraction over one steady window",
            ),
            key(
                "time.steady_window",
                Number,
                "s",
                Unset("one convective time L / U"),
                "> 0",
                "the simulated time between steady-state checks",
            ),
            key(
                "time.steady_wake_tolerance",
                Number,
                "diameters",
                Unset("0.01"),
                "> 0",
                "a cylinder run is steady only when its wake length also changes by less than this over one window",
            ),
            key(
                "time.cfl",
                Number,
                "",
                Value("0.25"),
                "(0, 1]",
                "the factor of the advective limit dt <= cfl h / max|v|",
            ),
            key(
                "time.dt_max",
                Number,
                "s",
                Unset("no bound"),
                "> 0",
                "an upper bound on the adaptive dt",
            ),
            key(
                "time.fixed_dt",
                Number,
                "s",
                Unset("the adaptive rule"),
                "> 0",
                "a fixed time step in place of the adaptive rule",
            ),
        ],
    },
    Section {
        header: "[solver]",
        about: "The pressure Poisson solve (preconditioned conjugate gradient) and the blow-up guard.",
        keys: &[
            key(
                "solver.tolerance",
                Number,
                "",
                Value("1e-6"),
                "(0, 1)",
                "the relative residual the pressure solve stops at",
            ),
            key(
                "solver.max_iterations",
                Integer,
                "",
                Value("5000"),
                ">= 1",
                "the pressure solve's iteration cap",
            ),
            key(
                "solver.blow_up_factor",
                Number,
                "",
                Value("20.0"),
                "> 1",
                "the blow-up guard: a run stops once max |v| exceeds this multiple of scales.speed",
            ),
            key(
                "solver.max_lost_particles",
                Integer,
                "",
                Value("0"),
                ">= 0",
                "the fluid particles that may leave the domain (free surface): one more stops the run with an error",
            ),
            key(
                "solver.surface_corrections",
                Integer,
                "",
                Value("2"),
                ">= 0",
                "free surface: how many times a step's pressure solve is repeated with the gradient of its own answer in the first-moment correction of the rows the surface cuts (each pass takes about a factor 15 off what is left; 0 lags the gradient a step, under which surface waves grow)",
            ),
            key(
                "solver.preconditioner",
                Words(&["jacobi", "two-level", "multigrid"]),
                "",
                Value("\"multigrid\""),
                "",
                "the conjugate gradient's preconditioner: a multigrid V-cycle on aggregates of 2 x 2 cells, level after level, built every step (both backends), the diagonal (both backends), or the diagonal plus an exact coarse solve on 2 x 2-spacing aggregates (CPU only)",
            ),
            key(
                "solver.projections",
                Integer,
                "",
                Value("1"),
                "1 to 8",
                "ISPH: the projections a step makes. The pressure solve inverts the SPH Laplacian, not the divergence of the SPH gradient the projection applies, so one projection leaves a divergence of order dt; each further one solves again with the projected velocity's divergence added to the source (the same matrix, warm-started) and projects v* with the summed pressure. Not under a free surface or WCSPH",
            ),
        ],
    },
    Section {
        header: "[output]",
        about: "What a run writes besides summary.json.",
        keys: &[
            key(
                "output.interval",
                Number,
                "s",
                Unset("end / 20"),
                "> 0",
                "the simulated time between output steps",
            ),
            key(
                "output.vtk",
                Bool,
                "",
                Value("true"),
                "",
                "whether to write ParaView files on output steps",
            ),
            key(
                "output.vtk_format",
                Words(&["binary", "ascii"]),
                "",
                Value("\"binary\""),
                "",
                "how the ParaView files store their arrays",
            ),
            key(
                "output.checkpoint_interval",
                Number,
                "s",
                Unset("the output interval"),
                "> 0",
                "the simulated time between checkpoints (a run also writes one when it stops)",
            ),
        ],
    },
    Section {
        header: "[scales]",
        about: "The reference length and speed behind Re, the normalised outputs and the steady window.",
        keys: &[
            key(
                "scales.length",
                Number,
                "m",
                Unset("the domain's shorter side"),
                "> 0",
                "the reference length L",
            ),
            key(
                "scales.speed",
                Number,
                "m/s",
                Unset("the fastest wall; required where no wall moves"),
                "> 0",
                "the reference speed U",
            ),
        ],
    },
    Section {
        header: "[validation]",
        about: "Optional: published data or an exact solution the run is compared with; the scene must be set up as the reference describes.",
        keys: &[
            key(
                "validation.reference",
                Words(&[
                    "ghia1982",
                    "poiseuille",
                    "couette",
                    "taylor-green",
                    "cylinder",
                    "dam-break",
                ]),
                "",
                Required,
                "ghia1982 at Re 100 or 1000; dam-break on one rectangular fluid region against the floor and the left side, gravity along -y",
                "what the run is compared with",
            ),
            key(
                "validation.times",
                Numbers,
                "s",
                Value("[]"),
                "in (0, time.end]; exact solutions and the dam break only; dt lands on each",
                "the times besides the end at which an exact solution is compared; the dam break's snapshot times (default T = t sqrt(2 g / a) = 1, 2 and 3)",
            ),
        ],
    },
];

/// Every key, in the docs' order.
pub fn all() -> impl Iterator<Item = &'static Key> {
    SECTIONS.iter().flat_map(|s| s.keys.iter())
}

/// The registry name of a dotted key as a case writes it: `walls[2].radius` ->
/// `walls[].radius`.
pub fn registry_name(dotted: &str) -> String {
    let mut out = String::with_capacity(dotted.len());
    let mut in_index = false;
    for c in dotted.chars() {
        match c {
            '[' => {
                in_index = true;
                out.push('[');
            }
            ']' => {
                in_index = false;
                out.push(']');
            }
            _ if in_index => {}
            _ => out.push(c),
        }
    }
    out
}

/// The entry of a dotted key (`fluid.viscosity`, `walls[2].radius`).
pub fn lookup(dotted: &str) -> Option<&'static Key> {
    let name = registry_name(dotted);
    all().find(|k| k.name == name)
}

/// Whether a dotted key names a table of the case (`fluid`, `domain.sides.top`,
/// `walls[0]`) rather than a value; "" is the top level.
pub fn is_table(dotted: &str) -> bool {
    let name = registry_name(dotted);
    name.is_empty() || all().any(|k| k.name.starts_with(&format!("{name}."))) || is_array(dotted)
}

/// Whether a dotted key names an array of tables (`walls`).
pub fn is_array(dotted: &str) -> bool {
    let name = registry_name(dotted);
    !name.is_empty() && all().any(|k| k.name.starts_with(&format!("{name}[].")))
}

/// The keys allowed directly in a table, in order: `density`, `viscosity`, `body_force`
/// for `fluid`; `fluid`, `drive`, ... among them at the top level.
pub fn children(table: &str) -> Vec<&'static str> {
    let name = registry_name(table);
    let mut out: Vec<&'static str> = Vec::new();
    for k in all() {
        let rest = if name.is_empty() {
            Some(k.name)
        } else {
            k.name
                .strip_prefix(name.as_str())
                .and_then(|r| r.strip_prefix('.'))
        };
        if let Some(rest) = rest {
            let child = rest.split(['.', '[']).next().unwrap_or(rest);
            if !out.contains(&child) {
                out.push(child);
            }
        }
    }
    out
}

/// How messages name a table: `[fluid]`, `[[walls]]`, "the top level".
pub fn table_label(table: &str) -> String {
    let name = registry_name(table);
    if name.is_empty() {
        "the top level".into()
    } else if let Some(array) = name.strip_suffix("[]") {
        format!("[[{array}]]")
    } else {
        format!("[{name}]")
    }
}

/// `a`, `b` and `c`, each in backticks.
pub fn quoted(words: &[&str]) -> String {
    let q: Vec<String> = words.iter().map(|w| format!("`{w}`")).collect();
    match q.len() {
        0 => String::new(),
        1 => q[0].clone(),
        n => format!("{} or {}", q[..n - 1].join(", "), q[n - 1]),
    }
}

/// The rewrite command `docs/cases.md` names, and its test prints.
pub const BLESS: &str = "TANGENT_BLESS=1 cargo test --release --test case_keys_are_documented";

/// `docs/cases.md`: every key with its kind, unit, default, range and meaning, by table.
pub fn render_markdown() -> String {
    let mut md = String::new();
    md.push_str("# Case file keys\n\n");
    md.push_str(&format!(
        "<!-- Written by `tangent::scene::keys::render_markdown` from the key registry in src/scene/keys.rs; rewrite with `{BLESS}`. -->\n\n"
    ));
    md.push_str(
        "A case is a TOML file in SI units. The tables below list every key the parser \
         accepts; any other key is refused, with the keys allowed in its table. A key \
         marked required inside an optional table is required where that table is present. \
         `--set KEY=VALUE` on the command line overrides any key (`walls[0].radius` reaches \
         into `[[walls]]`). A refusal names the file, the line and the key, and says what \
         the key is: ``case.toml:9: key `fluid.viscosity`: expected a number (the dynamic \
         viscosity mu, Pa s), found the string \"thick\"``.\n",
    );
    for s in SECTIONS {
        let title = if s.header.is_empty() {
            "Top level".to_string()
        } else {
            format!("`{}`", s.header)
        };
        md.push_str(&format!("\n## {title}\n\n{}\n\n", s.about));
        md.push_str("| key | value | unit | default | allowed | meaning |\n");
        md.push_str("|---|---|---|---|---|---|\n");
        for k in s.keys {
            let default = match k.default {
                WhenAbsent::Required => "required".to_string(),
                WhenAbsent::Value(v) => format!("`{v}`"),
                WhenAbsent::Unset(what) => what.to_string(),
            };
            let allowed = match k.kind {
                Kind::Words(words) if k.range.is_empty() => quoted(words),
                Kind::Words(words) => format!("{}; {}", quoted(words), k.range),
                _ => k.range.to_string(),
            };
            md.push_str(&format!(
                "| `{}` | {} | {} | {} | {} | {} |\n",
                k.name,
                k.kind.written().replace('|', "\\|"),
                k.unit,
                default,
                allowed.replace('|', "\\|"),
                k.meaning.replace('|', "\\|"),
            ));
        }
    }
    md
}
