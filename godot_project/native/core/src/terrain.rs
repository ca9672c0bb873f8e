//! Open ground: the terrain heightmap the hooves plant on (`kgts/terrain.py`, the same file
//! format and the same rule; docs/kgts-runtime.md "Terrain"). The ground between grid points
//! is the triangle mesh a game draws (each cell split along its diagonal from (i, j) to
//! (i + 1, j + 1)); outside the grid the edges continue, or a periodic terrain repeats.

use std::path::Path;
use std::sync::Arc;

use serde_json::Value;

use crate::doc::{DocResult, Node};
use crate::{load_json_file, parse_json, LoadError};

pub const FORMAT: &str = "muybridge-terrain";
pub const FORMAT_VERSION: i64 = 1;
/// the most grid points a terrain may have (a 1000 m square at 1 m cells)
pub const MAX_POINTS: usize = 1_002_001;
/// heights a horse can stand on (m): beyond this a file is a unit mistake
pub const MAX_HEIGHT: f64 = 1000.0;

#[derive(Debug, Clone, PartialEq)]
pub struct Terrain {
    pub origin: (f64, f64),
    pub cell: f64,
    /// points along x (a row) and along y
    pub columns: usize,
    pub rows: usize,
    pub periodic: bool,
    /// row by row (y), each row along x
    pub heights: Vec<f64>,
}

impl Terrain {
    pub fn load(path: &Path) -> Result<Terrain, LoadError> {
        let doc = load_json_file(path)?;
        Terrain::from_value(&doc, &path.display().to_string())
    }

    pub fn from_json_str(text: &str, origin: &str) -> Result<Terrain, LoadError> {
        Terrain::from_value(&parse_json(text, origin)?, origin)
    }

    pub fn from_value(doc: &Value, origin: &str) -> Result<Terrain, LoadError> {
        read_terrain(&Node::root(doc)).map_err(|e| LoadError::new(origin, e.to_string()))
    }

    /// Ground height (m) at world point (x, y).
    pub fn height(&self, x: f64, y: f64) -> f64 {
        let fx = self.grid(x, self.origin.0, self.columns);
        let fy = self.grid(y, self.origin.1, self.rows);
        let i = (fx.floor() as usize).min(self.columns - 2);
        let j = (fy.floor() as usize).min(self.rows - 2);
        let (u, v) = (fx - i as f64, fy - j as f64);
        let at = |a: usize, b: usize| self.heights[b * self.columns + a];
        let (h00, h10, h01, h11) = (at(i, j), at(i + 1, j), at(i, j + 1), at(i + 1, j + 1));
        if u >= v {
            h00 + u * (h10 - h00) + v * (h11 - h10)
        } else {
            h00 + v * (h01 - h00) + u * (h11 - h01)
        }
    }

    /// A world coordinate as a grid coordinate in [0, points - 1].
    fn grid(&self, w: f64, origin: f64, points: usize) -> f64 {
        let f = (w - origin) / self.cell;
        let span = (points - 1) as f64;
        if self.periodic {
            crate::kgts::floor_mod(f, span)
        } else {
            f.clamp(0.0, span)
        }
    }
}

fn read_terrain(root: &Node) -> DocResult<Terrain> {
    root.object(
        &[
            "format",
            "format_version",
            "origin",
            "cell",
            "columns",
            "rows",
            "heights",
        ],
        &["periodic"],
    )?;
    let format = root.at("format")?;
    if format.string()? != FORMAT {
        return Err(format.error(format!("not a terrain file (format must be \"{FORMAT}\")")));
    }
    let version = root.at("format_version")?;
    if version.integer(0)? != FORMAT_VERSION {
        return Err(version.error(format!("terrain format_version is not {FORMAT_VERSION}")));
    }
    let o = root.at("origin")?.items(2, Some(2))?;
    let origin = (o[0].number()?, o[1].number()?);
    let cell_node = root.at("cell")?;
    let cell = cell_node.number()?;
    if !(0.01..=100.0).contains(&cell) {
        return Err(cell_node.error(format!("cell must be in [0.01, 100] m, got {cell}")));
    }
    let columns = root.at("columns")?.integer(2)? as usize;
    let rows = root.at("rows")?.integer(2)? as usize;
    if columns.saturating_mul(rows) > MAX_POINTS {
        return Err(root.error(format!(
            "{columns} x {rows} points is more than {MAX_POINTS}"
        )));
    }
    let periodic = match root.get("periodic") {
        Some(p) => p.boolean()?,
        None => false,
    };
    let hn = root.at("heights")?;
    let items = hn.array()?;
    if items.len() != columns * rows {
        return Err(hn.error(format!(
            "expected {columns} x {rows} = {} numbers, got {}",
            columns * rows,
            items.len()
        )));
    }
    let mut heights = Vec::with_capacity(items.len());
    for node in hn.items(0, None)? {
        let h = node.number()?;
        if h.abs() > MAX_HEIGHT {
            return Err(node.error(format!("a height must be within +-{MAX_HEIGHT} m")));
        }
        heights.push(h);
    }
    let t = Terrain {
        origin,
        cell,
        columns,
        rows,
        periodic,
        heights,
    };
    if periodic {
        let c = columns;
        let edges_match = (0..c).all(|i| t.heights[i] == t.heights[(rows - 1) * c + i])
            && (0..rows).all(|j| t.heights[j * c] == t.heights[j * c + c - 1]);
        if !edges_match {
            return Err(root.error("a periodic terrain's last row and column must equal its first"));
        }
    }
    Ok(t)
}

/// A terrain seen from a frame placed on it (a herd horse's own world): the frame's origin
/// at model-world `origin`, turned by `yaw` about +z.
#[derive(Debug, Clone)]
pub struct Placed {
    pub terrain: Arc<Terrain>,
    origin: [f64; 3],
    cos: f64,
    sin: f64,
}

impl Placed {
    /// From a Godot-frame placement: origin (X, Y, Z) and yaw about +Y (the herd's).
    pub fn from_godot(terrain: Arc<Terrain>, origin: [f64; 3], yaw: f64) -> Placed {
        let (sin, cos) = yaw.sin_cos();
        // Godot (X, Y, Z) = model (-y, z, -x); a turn about Godot +Y is one about model +z
        let origin = [-origin[2], -origin[0], origin[1]];
        Placed {
            terrain,
            origin,
            cos,
            sin,
        }
    }

    /// The ground's height in the placed frame under its point (x, y).
    pub fn height(&self, x: f64, y: f64) -> f64 {
        let wx = self.cos * x - self.sin * y + self.origin[0];
        let wy = self.sin * x + self.cos * y + self.origin[1];
        self.terrain.height(wx, wy) - self.origin[2]
    }
}

/// What the hooves stand on: the plane z = 0, a terrain, or a terrain under a placed frame.
#[derive(Debug, Clone, Default)]
pub enum Ground {
    #[default]
    Flat,
    Terrain(Arc<Terrain>),
    Placed(Arc<Placed>),
}

impl Ground {
    #[inline]
    pub fn height(&self, x: f64, y: f64) -> f64 {
        match self {
            Ground::Flat => 0.0,
            Ground::Terrain(t) => t.height(x, y),
            Ground::Placed(p) => p.height(x, y),
        }
    }

    pub fn is_flat(&self) -> bool {
        matches!(self, Ground::Flat)
    }
}
