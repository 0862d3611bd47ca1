//! The static world exactly as the planner sees it (docs/method.md §0 and §2).
//!
//! A [`World`] is built from a validated [`Scenario`]: the static obstacles become parry
//! shapes, the narrow passages are closed by virtual obstacles, the world is normalised to
//! the unit square, and the Bump-Surface is built over it. Every query answers in world
//! units.

pub mod bump;
pub mod narrow;
pub mod normalize;

use parry2d_f64::na::Point2;

pub use bump::BumpSurface;
pub use narrow::{BorderSide, Side, VirtualObstacle};
pub use normalize::Normalization;

use crate::geometry::{Bounds, Clearance, DiscCover, DistanceField, Footprint, ObstacleSet, Pose2};
use crate::scenario::Scenario;
use crate::{Error, Result};
use parry2d_f64::na::Vector2;

/// Grid step of the distance field, in units of the robot's smaller side: fine enough that
/// the field's bound is within a few percent of the robot's width of the truth, so exact
/// clearance queries are needed only in a thin band around `d_safe`.
const FIELD_STEP: f64 = 0.05;

/// The static world of a scenario, with everything the planner derives from it.
#[derive(Debug, Clone)]
pub struct World {
    bounds: Bounds,
    normalization: Normalization,
    footprint: Footprint,
    /// The scenario's obstacles.
    real: ObstacleSet,
    virtuals: Vec<VirtualObstacle>,
    /// Real and virtual obstacles together: what the planner avoids.
    planning: ObstacleSet,
    /// Distance field of `planning`, to skip exact clearance queries far from obstacles.
    field: DistanceField,
    /// The robot's rectangle as discs, for bounds from `field`.
    cover: DiscCover,
    bump: BumpSurface,
    /// What it was built from; `None` for a world with obstacles added since.
    inputs: Option<WorldInputs>,
}

/// What [`World::new`] reads of a scenario: two scenarios that agree on it have the same
/// world (the trials of a study in one world, their movers apart), so one build serves
/// both.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldInputs {
    world: crate::scenario::WorldBounds,
    robot: crate::scenario::Robot,
    static_obstacles: Vec<crate::scenario::StaticObstacle>,
    fill_narrow_passages: bool,
    d_safe: f64,
    grid: usize,
}

impl WorldInputs {
    /// What the world of `scenario` is built from.
    pub fn of(scenario: &Scenario) -> Self {
        WorldInputs {
            world: scenario.world.clone(),
            robot: scenario.robot.clone(),
            static_obstacles: scenario.static_obstacles.clone(),
            fill_narrow_passages: scenario.planner.fill_narrow_passages,
            d_safe: scenario.planner.d_safe,
            grid: scenario.planner.grid,
        }
    }
}

impl World {
    /// Builds the world of a scenario (assumed validated, as every constructor of
    /// [`Scenario`] does): from its [`WorldInputs`] alone.
    pub fn new(scenario: &Scenario) -> Result<Self> {
        let w = &scenario.world;
        let bounds = Bounds::new(w.xmin, w.ymin, w.xmax, w.ymax);
        let r = &scenario.robot;
        let footprint = r.footprint();
        let real = scenario.static_obstacle_set()?;
        let virtuals = if scenario.planner.fill_narrow_passages {
            narrow::fill_narrow_passages(&real, &bounds, 2.0 * r.width)
        } else {
            Vec::new()
        };
        let band = scenario.planner.d_safe + r.length + r.width;
        let step = FIELD_STEP * footprint.width.min(footprint.length);
        let field = |planning: &ObstacleSet, bounds: &Bounds| {
            Ok(DistanceField::new(planning, bounds, step, band))
        };
        let mut world = Self::assemble(
            bounds,
            footprint,
            real,
            virtuals,
            scenario.planner.grid,
            field,
        )?;
        world.inputs = Some(WorldInputs::of(scenario));
        Ok(world)
    }

    /// Whether this is the world of `scenario` (built from the same [`WorldInputs`]).
    pub fn is_world_of(&self, scenario: &Scenario) -> bool {
        self.inputs.as_ref() == Some(&WorldInputs::of(scenario))
    }

    /// The same world with more obstacles that the planner must avoid (the collision
    /// area of a head-on encounter, for the local detour), given as convex polygons.
    pub fn with_extra_obstacles(&self, extra: &[Vec<Point2<f64>>], grid: usize) -> Result<Self> {
        let mut virtuals = self.virtuals.clone();
        virtuals.extend(extra.iter().map(|polygon| VirtualObstacle {
            polygon: polygon.clone(),
            between: (Side::Extra, Side::Extra),
            gap: 0.0,
        }));
        // this world's field with the extra obstacles' edges added: the field of all of
        // them, value for value, at the cost of the extra ones alone
        let field = |_: &ObstacleSet, _: &Bounds| -> Result<DistanceField> {
            let extra =
                ObstacleSet::new(extra.to_vec()).map_err(|e| Error::argument("obstacles", e))?;
            Ok(self.field.with_extra(&extra))
        };
        Self::assemble(
            self.bounds,
            self.footprint,
            self.real.clone(),
            virtuals,
            grid,
            field,
        )
    }

    /// The world of `real` and `virtuals`, its Bump-Surface over a `grid` and its
    /// distance field (`field`, given the planning obstacles and the bounds).
    fn assemble(
        bounds: Bounds,
        footprint: Footprint,
        real: ObstacleSet,
        virtuals: Vec<VirtualObstacle>,
        grid: usize,
        field: impl FnOnce(&ObstacleSet, &Bounds) -> Result<DistanceField>,
    ) -> Result<Self> {
        let mut all: Vec<Vec<Point2<f64>>> = real.polygons().to_vec();
        all.extend(virtuals.iter().map(|v| v.polygon.clone()));
        let planning = ObstacleSet::new(all).map_err(|e| Error::argument("obstacles", e))?;
        let normalization = Normalization::of(&bounds);
        let bump = BumpSurface::build(grid, &normalization, &bounds, &planning)?;
        let field = field(&planning, &bounds)?;
        Ok(World {
            bounds,
            normalization,
            footprint,
            real,
            virtuals,
            planning,
            field,
            cover: footprint.disc_cover(),
            bump,
            inputs: None,
        })
    }

    /// The world's rectangle, world units.
    pub fn bounds(&self) -> &Bounds {
        &self.bounds
    }

    /// The map to and from the unit square.
    pub fn normalization(&self) -> &Normalization {
        &self.normalization
    }

    /// The robot's rectangle.
    pub fn footprint(&self) -> &Footprint {
        &self.footprint
    }

    /// The scenario's static obstacles.
    pub fn obstacles(&self) -> &ObstacleSet {
        &self.real
    }

    /// The virtual obstacles that close narrow passages.
    pub fn virtual_obstacles(&self) -> &[VirtualObstacle] {
        &self.virtuals
    }

    /// Real and virtual obstacles together.
    pub fn planning_obstacles(&self) -> &ObstacleSet {
        &self.planning
    }

    /// Free room around a point: its distance to the nearest obstacle (real or virtual)
    /// or to the border; 0 inside an obstacle.
    pub fn room_at(&self, x: f64, y: f64) -> f64 {
        let p = Point2::new(x, y);
        self.planning
            .distance_to_point(&p)
            .min(self.bounds().inner_distance(&p))
    }

    /// Whether `point` lies at least `margin` from every obstacle (real or virtual):
    /// the distance field decides where its bound does, an exact query elsewhere.
    pub fn keeps_from_obstacles(&self, point: &Point2<f64>, margin: f64) -> bool {
        self.field.lower_bound(point) >= margin || self.planning.distance_to_point(point) >= margin
    }

    /// The Bump-Surface.
    pub fn bump_surface(&self) -> &BumpSurface {
        &self.bump
    }

    /// Clearance of the robot at `pose`: the distance from its rectangle to the nearest
    /// obstacle (virtual ones included when `include_virtual`) or the world's border, 0
    /// when touching or overlapping (no penetration depth).
    pub fn clearance(&self, pose: &Pose2, include_virtual: bool) -> f64 {
        self.clearance_below(pose, include_virtual, f64::INFINITY)
    }

    /// Like [`World::clearance`], but any value of `cutoff` or more is reported as
    /// `cutoff`: obstacles farther than that are not measured, which is much faster when
    /// only "is it at least `cutoff`?" and the shortfall matter.
    pub fn clearance_below(&self, pose: &Pose2, include_virtual: bool, cutoff: f64) -> f64 {
        self.clearance_query(include_virtual).at(pose, cutoff)
    }

    /// [`World::clearance_below`] for a reference point and a unit heading vector, the
    /// planner's hot path (no angle computed). Virtual obstacles count.
    pub fn clearance_at_heading(
        &self,
        position: &Point2<f64>,
        heading: &Vector2<f64>,
        cutoff: f64,
    ) -> f64 {
        self.clearance_query(true)
            .at_heading(position, heading, cutoff)
    }

    /// The clearance query over real and virtual obstacles: exact answers, and cheap
    /// sound lower bounds ([`Clearance::lower_bound`]).
    pub fn planning_clearance(&self) -> Clearance<'_> {
        self.clearance_query(true)
    }

    fn clearance_query(&self, include_virtual: bool) -> Clearance<'_> {
        let (obstacles, field) = if include_virtual {
            (&self.planning, Some((&self.field, &self.cover)))
        } else {
            (&self.real, None)
        };
        Clearance {
            obstacles,
            field,
            bounds: &self.bounds,
            footprint: &self.footprint,
        }
    }
}
