//! `KgtsTerrain`: a terrain heightmap (API.md; `muybridge_core::terrain`) for the runtime to
//! plant on (`KgtsRuntime.set_terrain`) and for the game to draw: `build_mesh()` is exactly
//! the surface the hooves stand on (the same triangles), in Godot's frame.

use std::sync::Arc;

use godot::classes::mesh::{ArrayType, PrimitiveType};
use godot::classes::ArrayMesh;
use godot::prelude::*;
use muybridge_core::pose::to_godot;
use muybridge_core::terrain::Terrain;

use crate::convert::{fs_path, gs};

#[derive(GodotClass)]
#[class(base = RefCounted, init, tool)]
pub struct KgtsTerrain {
    pub(crate) inner: Option<Arc<Terrain>>,
    last_error: GString,
}

#[godot_api]
impl KgtsTerrain {
    /// Reads a `*.terrain.json` file; `false` + `last_error()` on failure (the terrain held
    /// before stays).
    #[func]
    fn load(&mut self, path: GString) -> bool {
        match Terrain::load(&fs_path(&path)) {
            Ok(t) => {
                self.inner = Some(Arc::new(t));
                self.last_error = GString::new();
                true
            }
            Err(e) => {
                self.last_error = gs(e.to_string());
                false
            }
        }
    }

    #[func]
    fn last_error(&self) -> GString {
        self.last_error.clone()
    }

    #[func]
    fn is_loaded(&self) -> bool {
        self.inner.is_some()
    }

    #[func]
    fn is_periodic(&self) -> bool {
        self.inner.as_ref().is_some_and(|t| t.periodic)
    }

    /// The ground's height (Godot Y) under a Godot-frame point (its X and Z); 0 unloaded.
    #[func]
    fn height_at(&self, position: Vector3) -> f64 {
        // Godot (X, Y, Z) = model (-y, z, -x)
        self.inner
            .as_ref()
            .map_or(0.0, |t| t.height(-position.z as f64, -position.x as f64))
    }

    /// One tile's extent in Godot's frame: (X, Z) of the grid's far corner from its origin
    /// corner (a periodic terrain repeats by these steps).
    #[func]
    fn get_tile_step(&self) -> Vector2 {
        self.inner.as_ref().map_or(Vector2::ZERO, |t| {
            let lx = (t.columns - 1) as f64 * t.cell;
            let ly = (t.rows - 1) as f64 * t.cell;
            Vector2::new(-ly as f32, -lx as f32)
        })
    }

    /// The grid as a mesh in Godot's frame: one vertex per grid point (with a smooth normal),
    /// two triangles per cell split as the runtime splits them; empty unloaded.
    #[func]
    fn build_mesh(&self) -> Gd<ArrayMesh> {
        let mut mesh = ArrayMesh::new_gd();
        let Some(t) = self.inner.as_ref() else {
            return mesh;
        };
        let (nx, ny) = (t.columns, t.rows);
        let h = |i: usize, j: usize| t.heights[j * nx + i];
        let mut verts = PackedVector3Array::new();
        let mut normals = PackedVector3Array::new();
        for j in 0..ny {
            for i in 0..nx {
                let x = t.origin.0 + i as f64 * t.cell;
                let y = t.origin.1 + j as f64 * t.cell;
                let p = to_godot([x, y, h(i, j)]);
                verts.push(Vector3::new(p[0] as f32, p[1] as f32, p[2] as f32));
                // central differences inside, one-sided at the edges
                let (i0, i1) = (i.saturating_sub(1), (i + 1).min(nx - 1));
                let (j0, j1) = (j.saturating_sub(1), (j + 1).min(ny - 1));
                let dx = (h(i1, j) - h(i0, j)) / ((i1 - i0) as f64 * t.cell);
                let dy = (h(i, j1) - h(i, j0)) / ((j1 - j0) as f64 * t.cell);
                let n = to_godot([-dx, -dy, 1.0]);
                normals.push(Vector3::new(n[0] as f32, n[1] as f32, n[2] as f32).normalized());
            }
        }
        let mut index = PackedInt32Array::new();
        for j in 0..ny - 1 {
            for i in 0..nx - 1 {
                let a = (j * nx + i) as i32;
                let (b, c, d) = (a + 1, a + nx as i32, a + nx as i32 + 1);
                // split along a-d as Terrain::height; Godot's front faces wind clockwise
                for v in [a, d, b, a, c, d] {
                    index.push(v);
                }
            }
        }
        let mut arrays = VarArray::new();
        arrays.resize(ArrayType::MAX.ord() as usize, &Variant::nil());
        arrays.set(ArrayType::VERTEX.ord() as usize, &verts.to_variant());
        arrays.set(ArrayType::NORMAL.ord() as usize, &normals.to_variant());
        arrays.set(ArrayType::INDEX.ord() as usize, &index.to_variant());
        mesh.add_surface_from_arrays(PrimitiveType::TRIANGLES, &arrays);
        mesh
    }
}
