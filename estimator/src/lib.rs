//! The terrain estimator: the front plane and its edge (`p_front`,
//! `theta_front` of docs/model.md §2) measured by the robot itself, from
//! the range scans of a sensor on its head and, once wheels rest on the
//! front plane, from their contacts.
//!
//! The paper (*Motion control of a snake robot moving between two
//! non-parallel planes*) takes the planes as given and names an unknown
//! environment as its open problem; it suggests a laser range finder on the
//! head. This crate needs neither the controller's
//! loop nor the simulation: give it scans ([`TerrainEstimator::add_scan`]),
//! contacts ([`TerrainEstimator::add_contact`]), and ask for an
//! [`Estimate`] whenever a new one is wanted. Its buffers are sized once, at
//! construction; adding and estimating allocate nothing.
//!
//! The world frame is the rear plane's (its `z = 0`), as the head pose is
//! measured in it. Each scan point is the rear plane's (within `tolerance`
//! of `z = 0`, unless it lies on the last estimate's front plane clear
//! beyond its edge) or a candidate of the rest. From the candidates:
//!
//! - the **front plane**: RANSAC over the candidates and the contacts,
//!   among planes tilted at most 45° (the controller's limit), then
//!   weighted total least squares over its inliers;
//! - the **riser** of a step up: the candidates above the rear plane and
//!   below the front one, seen along the front plane's normal (the vertical
//!   while it is unseen), and a RANSAC line through those seen across it,
//!   not along it (points in one upright fan's plane lie in a line through
//!   the sensor whatever surface they are on): the riser is taken
//!   perpendicular to the front plane, its lean not fitted (its points fix
//!   its line only); the edge is where it meets the front plane;
//! - the **end of the rear plane** of a step down: the rear plane's last
//!   point before a ray that falls past it (in one scan, or one ray from one
//!   scan to the next), halfway to where that ray would have met `z = 0`,
//!   where that point lies above the front plane; a line through these
//!   samples (RANSAC, then least squares); the edge is where the vertical
//!   plane through it meets the front plane;
//! - the **foot of the riser** of a step up too low for candidates between
//!   its planes: the rear plane's last point before a reading above it,
//!   halfway to that reading, where the front plane lies above the rear
//!   one; a line through these, as for a step down, where the front plane
//!   lies more than the tolerance and the noise above it (a front plane
//!   that rises through the rear plane's band with no step has a "foot"
//!   where its points leave the band, at the tolerance's height);
//! - no edge may lie across the rear plane: an edge (a new fit, or the one
//!   kept) with more than a stray reading or two of the last readings on
//!   the rear plane clear beyond it, off the front plane, is dropped (a fit
//!   that mixes surfaces puts it there);
//! - once full, the rings of the riser's candidates, the tops and the edge
//!   samples replace the kept item nearest a new one (seen from above), not
//!   the oldest: the edge's direction comes from their spread along it;
//! - the edge does not move: a new fit replaces the one kept only where it
//!   is surer of it, and none does after [`TerrainEstimator::freeze_edge`];
//! - before the head rises above a step up, the front plane is out of
//!   sight: the riser's top (the last riser point of a scan before a ray
//!   that passes over it) gives the edge line, and the front plane is taken
//!   through it with its `x_f` axis horizontal (its tilt across the edge is
//!   then unknown: [`Uncertainty::tilt`] is `None`); once the tops' ring is
//!   full a new top replaces the kept one nearest it, so that the tops keep
//!   the stretch of edge the approach saw.

mod line;
mod plane;
mod rng;

use controller::Terrain;
use nalgebra::{Matrix3, Vector2, Vector3};
use plane::{Plane, Search, Weighted};
use rng::SplitMix64;

/// How the estimator reads scans and fits planes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Config {
    /// Readings at or beyond this range are no return \[m\].
    pub range_max: f64,
    /// Standard deviation of a range reading \[m\].
    pub range_noise: f64,
    /// Largest distance of an inlier from its plane or line \[m\].
    pub tolerance: f64,
    /// Scan points kept in each ring (the front plane's and the rest
    /// replace their oldest; the edge's rings keep their spread, see the
    /// crate's documentation); the edge samples' and tops' rings hold a
    /// quarter of it.
    pub capacity: usize,
    /// RANSAC draws per fit.
    pub iterations: usize,
    /// Largest gap between the two points that bracket an edge sample \[m\].
    pub max_spacing: f64,
    /// A contact's weight in the front plane's fit, relative to a scan point's.
    pub contact_weight: f64,
    pub seed: u64,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            range_max: 2.0,
            range_noise: 0.005,
            tolerance: 0.015,
            capacity: 3000,
            iterations: 150,
            max_spacing: 0.02,
            contact_weight: 4.0,
            seed: 1,
        }
    }
}

/// One ray of a scan: where it starts, its unit direction (world frame)
/// and the range read along it (`NaN`: a dropout; `>= range_max`: no return).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    pub origin: [f64; 3],
    pub direction: [f64; 3],
    pub range: f64,
}

/// What the estimate rests on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Seen {
    /// The front plane and the riser of a step up (or, for a step too low
    /// for riser points between its planes, the riser's foot).
    StepUp,
    /// The front plane and the end of the rear plane of a step down.
    StepDown,
    /// The riser of a step up and its top only: the front plane's tilt
    /// across the edge is assumed zero.
    RiserTop,
}

/// One standard deviation of the estimate, from the fits' residuals.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Uncertainty {
    /// Of the front plane's height at `p_front`, along its normal \[m\].
    pub height: f64,
    /// Of the front plane's normal \[rad\] (`None`: not observed).
    pub tilt: Option<f64>,
    /// Of the edge's horizontal position at `p_front` \[m\].
    pub edge: f64,
    /// Of the edge's direction \[rad\].
    pub yaw: f64,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    pub terrain: Terrain,
    pub seen: Seen,
    pub sigma: Uncertainty,
    /// Inliers of the front plane (scan points and contacts) and samples of the edge.
    pub front_points: usize,
    pub edge_points: usize,
}

/// A ring of at most `capacity` items, the oldest replaced first.
#[derive(Clone, Debug)]
struct Ring<T> {
    items: Vec<T>,
    next: usize,
}

impl<T: Copy> Ring<T> {
    fn new(capacity: usize) -> Self {
        Ring {
            items: Vec::with_capacity(capacity.max(1)),
            next: 0,
        }
    }

    fn push(&mut self, item: T) {
        if self.items.len() < self.items.capacity() {
            self.items.push(item);
        } else {
            self.items[self.next] = item;
            self.next = (self.next + 1) % self.items.len();
        }
    }

    /// Add `item`; once full, in place of the kept item nearest it seen
    /// from above (`at`: an item's horizontal position), not the oldest, so
    /// that the items keep the spread they were read over.
    fn push_spread(&mut self, item: T, at: impl Fn(&T) -> Vector2<f64>) {
        if self.items.len() < self.items.capacity() {
            self.items.push(item);
            return;
        }
        let here = at(&item);
        let gap = |t: &T| (at(t) - here).norm_squared();
        let nearest = self
            .items
            .iter()
            .enumerate()
            .min_by(|(_, a), (_, b)| gap(a).total_cmp(&gap(b)))
            .map(|(i, _)| i);
        if let Some(i) = nearest {
            self.items[i] = item;
        }
    }
}

/// Where a ray's reading lies.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Reading {
    /// A dropout: nothing known.
    Unknown,
    /// No return within range.
    Open,
    /// On the rear plane, above it, below it.
    Rear(Vector3<f64>),
    Above(Vector3<f64>),
    Below(Vector3<f64>),
}

/// A riser-top candidate: the last point of a scan on the riser, and the
/// next ray, which passed over it.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Top {
    point: Vector3<f64>,
    origin: Vector3<f64>,
    direction: Vector3<f64>,
}

/// A sample of the edge seen from above: halfway between the two points
/// that bracket it.
#[derive(Clone, Copy, Debug, PartialEq)]
struct EdgeSample {
    at: Vector2<f64>,
    /// The rear plane's point's height.
    z: f64,
    /// From one bracketing point to the other: the edge lies anywhere between.
    gap: Vector2<f64>,
    /// The variance of `at` from the range noise of the bracketing readings \[m²\].
    noise2: f64,
}

/// A line through edge samples, with the standard deviations of its
/// least-squares fit from each sample's own variance.
#[derive(Clone, Copy, Debug, PartialEq)]
struct SampledLine {
    line: line::Line,
    /// Of the line's offset at its centroid \[m\].
    offset: f64,
    /// Of its direction \[rad\].
    turn: f64,
}

impl SampledLine {
    /// The line's fit and its standard deviations, `samples` those fitted:
    /// a sample's variance across the line is that of a point uniform over
    /// its gap, `(gap . n)^2 / 12`, plus its readings' noise; the fit's
    /// (unweighted) offset and slope then have the variances
    /// `sum(var_i) / n^2` and `sum(s_i^2 var_i) / sum(s_i^2)^2`, `s_i` a
    /// sample's position along the line from the centroid. Neither is less
    /// than the fit's residuals give.
    fn of(line: line::Line, samples: impl Iterator<Item = EdgeSample>) -> Self {
        let normal = Vector2::new(-line.direction.y, line.direction.x);
        let (mut count, mut sum_var, mut sum_s2, mut sum_s2_var) = (0usize, 0.0, 0.0, 0.0);
        for q in samples {
            let var = normal.dot(&q.gap).powi(2) / 12.0 + q.noise2;
            let s = line.direction.dot(&(q.at - line.point));
            count += 1;
            sum_var += var;
            sum_s2 += s * s;
            sum_s2_var += s * s * var;
        }
        let n = line.inliers as f64;
        let spread = (line.spread * n.sqrt()).max(1e-12);
        SampledLine {
            line,
            offset: (sum_var.sqrt() / count.max(1) as f64).max(line.rms / n.sqrt()),
            turn: (sum_s2_var.sqrt() / sum_s2.max(1e-24)).max(line.rms / spread),
        }
    }
}

/// The plane through the edge that bounds the front plane: the riser of a
/// step up, or the vertical plane through a line of samples where the rear
/// plane ends (at a step down's edge, or at a low step up's riser foot).
#[derive(Clone, Copy, Debug, PartialEq)]
enum EdgePlane {
    Riser(Plane),
    RearEnd(SampledLine),
}

impl EdgePlane {
    /// The standard deviations of the edge's position at `at` \[m\] and of
    /// its direction \[rad\]: a riser's from its fit's residuals (at least
    /// the sensor's `noise`), a line of samples' from theirs
    /// ([`SampledLine::of`]).
    fn sigmas(&self, noise: f64, at: &Vector3<f64>) -> (f64, f64) {
        match self {
            EdgePlane::Riser(r) => (
                r.offset_sigma(noise, at),
                r.turn_sigma(noise, &Vector3::z()),
            ),
            EdgePlane::RearEnd(e) => {
                let arm = e.line.direction.dot(&(at.xy() - e.line.point));
                ((e.offset.powi(2) + (arm * e.turn).powi(2)).sqrt(), e.turn)
            }
        }
    }

    /// How unsure the fit is of the edge: the standard deviation of its
    /// position at its centre \[m\] plus that of its direction \[rad\] over
    /// a metre.
    fn doubt(&self, noise: f64) -> f64 {
        let centre = match self {
            EdgePlane::Riser(r) => r.point,
            EdgePlane::RearEnd(e) => Vector3::new(e.line.point.x, e.line.point.y, 0.0),
        };
        let (edge, yaw) = self.sigmas(noise, &centre);
        edge + yaw
    }

    fn plane(&self) -> Plane {
        match self {
            EdgePlane::Riser(p) => *p,
            EdgePlane::RearEnd(SampledLine { line: l, .. }) => Plane {
                point: Vector3::new(l.point.x, l.point.y, 0.0),
                normal: Vector3::new(-l.direction.y, l.direction.x, 0.0),
                axes: [Vector3::zeros(); 2],
                spread: [l.spread, 0.0],
                rms: l.rms,
                weight: l.inliers as f64,
                inliers: l.inliers,
            },
        }
    }
}

/// What new scan points are sorted by (see [`TerrainEstimator::keep`]).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Sorter {
    front: Plane,
    edge_point: Vector3<f64>,
    ahead: Vector3<f64>,
    edge: EdgePlane,
}

/// The estimator (see the crate's documentation).
#[derive(Clone, Debug)]
pub struct TerrainEstimator {
    config: Config,
    /// Scan points off the rear plane: on the front plane of the last
    /// estimate (beyond its edge), and the rest (riser, or not yet known).
    front_points: Ring<Weighted>,
    /// Scan points on the last estimate's riser, below its front plane.
    riser_points: Ring<Weighted>,
    points: Ring<Weighted>,
    /// The last estimate's front plane, a point of its edge, the horizontal
    /// direction across the edge toward the front plane, and the edge's
    /// plane, to sort new points by.
    sorter: Option<Sorter>,
    /// Each ray's last kept point: a ray that reads the same spot again
    /// (the robot at rest) adds nothing.
    kept: Vec<Vector3<f64>>,
    contacts: Ring<Weighted>,
    /// The last readings on the rear plane (an edge must not lie across them).
    rear: Ring<Vector3<f64>>,
    /// Samples of the rear plane's end.
    frontier: Ring<EdgeSample>,
    /// Samples of a step up's riser foot, the rear plane's end where the
    /// next reading lies above it.
    foot: Ring<EdgeSample>,
    tops: Ring<Top>,
    /// Each ray's last reading (fans one after the other), for the end of
    /// the rear plane seen from one scan to the next.
    last: Vec<Reading>,
    rays_per_fan: usize,
    /// The last riser or end of the rear plane found (the edge's plane, and
    /// its line's samples for a step down): used once it is out of sight.
    edge_plane: Option<EdgePlane>,
    /// The edge kept as it is from now on ([`TerrainEstimator::freeze_edge`]).
    edge_frozen: bool,
    /// The sensor's origin in the last scan (on the rear plane's side of a
    /// step up's riser while the front plane is out of sight).
    sensor_at: Vector3<f64>,
    /// Scratch of the fits, sized once.
    fit_points: Vec<Weighted>,
    flat: Vec<Vector2<f64>>,
    /// The edge samples whose positions `flat` holds.
    flat_samples: Vec<EdgeSample>,
    /// Where each of `flat`'s points was seen from, in its plane.
    flat_from: Vec<Vector2<f64>>,
    top_points: Vec<Weighted>,
    rng: SplitMix64,
}

/// The cosine of the largest tilt of a front plane (the controller's 45°).
const COS_MAX_TILT: f64 = std::f64::consts::FRAC_1_SQRT_2;

/// How far beyond the edge a reading near the rear plane's height is
/// taken for the front plane's where it lies on it \[m\].
const CLEAR_OF_EDGE: f64 = 0.05;

/// The fewest points a riser's line is found with, and samples the end
/// of the rear plane is.
const RISER_INLIERS: usize = 15;
const REAR_END_INLIERS: usize = 10;

/// The most readings on the rear plane an edge may have clear beyond it,
/// off the front plane (the sensor's stray readings).
const REAR_BEYOND_MAX: usize = 2;

/// The sine of the smallest angle between a riser's line and the sight
/// line to one of its points from where the sensor read it (20°). An
/// upright fan's points on a surface seen along it (the top of a step
/// lower than the sensor, a lower plane rising beyond a step down's edge)
/// lie in the fan's vertical plane, in a line through the sensor: such a
/// line is no riser.
const SIN_MIN_SIGHT: f64 = 0.342;

/// Whether a point at `p`, read from `from` (both in the line's plane), is
/// seen across `line` rather than along it.
fn seen_across(line: &line::Line, p: &Vector2<f64>, from: &Vector2<f64>) -> bool {
    let sight = p - from;
    let across = line.direction.x * sight.y - line.direction.y * sight.x;
    across.abs() >= SIN_MIN_SIGHT * sight.norm()
}

impl TerrainEstimator {
    /// An estimator for scans of `fans` fans of at most `rays_per_fan` rays.
    pub fn new(config: Config, fans: usize, rays_per_fan: usize) -> Self {
        let contacts = 200;
        TerrainEstimator {
            config,
            front_points: Ring::new(config.capacity),
            riser_points: Ring::new(config.capacity),
            points: Ring::new(config.capacity),
            sorter: None,
            kept: vec![Vector3::repeat(f64::INFINITY); fans * rays_per_fan],
            contacts: Ring::new(contacts),
            rear: Ring::new(config.capacity),
            frontier: Ring::new(config.capacity / 4),
            foot: Ring::new(config.capacity / 4),
            tops: Ring::new(config.capacity / 4),
            last: vec![Reading::Unknown; fans * rays_per_fan],
            rays_per_fan,
            edge_plane: None,
            edge_frozen: false,
            sensor_at: Vector3::zeros(),
            fit_points: Vec::with_capacity(3 * config.capacity + contacts),
            flat: Vec::with_capacity(2 * config.capacity),
            flat_samples: Vec::with_capacity(config.capacity / 4),
            flat_from: Vec::with_capacity(2 * config.capacity),
            top_points: Vec::with_capacity(config.capacity / 4),
            rng: SplitMix64::new(config.seed),
        }
    }

    pub fn config(&self) -> &Config {
        &self.config
    }

    /// Forget everything measured.
    pub fn clear(&mut self) {
        self.points.items.clear();
        self.front_points.items.clear();
        self.riser_points.items.clear();
        self.sorter = None;
        self.kept.fill(Vector3::repeat(f64::INFINITY));
        self.contacts.items.clear();
        self.rear.items.clear();
        self.frontier.items.clear();
        self.foot.items.clear();
        self.tops.items.clear();
        self.last.fill(Reading::Unknown);
        self.edge_plane = None;
        self.edge_frozen = false;
    }

    /// Keep the edge found as it is from now on (the front plane is still
    /// refined): once the head is over the edge, the sensor sees the riser
    /// from above or not at all, worse than it did on the way to it. No
    /// effect before an edge is found.
    pub fn freeze_edge(&mut self) {
        self.edge_frozen = self.edge_plane.is_some();
    }

    fn read(&self, ray: &Ray) -> Reading {
        let r = ray.range;
        if r.is_nan() || r <= 0.0 {
            return Reading::Unknown;
        }
        if r >= self.config.range_max {
            return Reading::Open;
        }
        let p = Vector3::from(ray.origin) + Vector3::from(ray.direction) * r;
        if !p.iter().all(|x| x.is_finite()) {
            Reading::Unknown
        } else if p.z.abs() <= self.config.tolerance && !self.on_front_beyond(&p) {
            Reading::Rear(p)
        } else if p.z > 0.0 {
            Reading::Above(p)
        } else {
            Reading::Below(p)
        }
    }

    /// Whether `p` lies on the last estimate's front plane, clear beyond its
    /// edge (by [`CLEAR_OF_EDGE`]). A front plane that rises through the
    /// rear plane's height away from the edge (a step down's lower plane
    /// pitched up) has a band within the tolerance of `z = 0`; read as the
    /// rear plane, that band would be cut out of the front plane's points
    /// by their noisy heights, those just below it kept on its near side and
    /// those just above it on its far side, which tilts the plane (docs/sensing.md).
    fn on_front_beyond(&self, p: &Vector3<f64>) -> bool {
        let tol = self.config.tolerance;
        self.sorter.is_some_and(|k| {
            k.front.distance(p).abs() <= tol && k.ahead.dot(&(p - k.edge_point)) > CLEAR_OF_EDGE
        })
    }

    /// A sample of the rear plane's end between its point `rear` and the
    /// ray that fell past it: halfway to where that ray meets `z = 0`
    /// (a geometric point: only `rear` carries the range noise).
    fn frontier_sample(&mut self, rear: &Vector3<f64>, ray: &Ray) {
        let (o, d) = (Vector3::from(ray.origin), Vector3::from(ray.direction));
        if d.z >= -1e-6 {
            return;
        }
        let on_rear = o + d * (-o.z / d.z);
        if let Some(q) = self.bracketed(rear, &on_rear.xy(), 1) {
            self.frontier.push_spread(q, |q| q.at);
        }
    }

    /// A sample of a riser's foot between the rear plane's point `rear` and
    /// the next reading `above`, which met the riser or the step's top:
    /// halfway between them, seen from above.
    fn foot_sample(&mut self, rear: &Vector3<f64>, above: &Vector3<f64>) {
        if let Some(q) = self.bracketed(rear, &above.xy(), 2) {
            self.foot.push_spread(q, |q| q.at);
        }
    }

    /// The edge sample between the rear plane's point `rear` and the
    /// horizontal point `b` that bracket it, `noisy` of the two read by the
    /// sensor: halfway, where they are at most `max_spacing` apart.
    fn bracketed(&self, rear: &Vector3<f64>, b: &Vector2<f64>, noisy: u32) -> Option<EdgeSample> {
        let a = rear.xy();
        let gap = b - a;
        (gap.norm() <= self.config.max_spacing).then(|| EdgeSample {
            at: (a + b) / 2.0,
            z: rear.z,
            gap,
            // half of each reading's error moves the midpoint
            noise2: f64::from(noisy) * (self.config.range_noise / 2.0).powi(2),
        })
    }

    /// One scan of fan `fan`: its rays in the fan's order.
    pub fn add_scan(&mut self, fan: usize, rays: &[Ray]) {
        let base = fan * self.rays_per_fan;
        if let Some(ray) = rays.first() {
            self.sensor_at = ray.origin.into();
        }
        let mut previous: Option<(Reading, Ray)> = None;
        for (i, ray) in rays.iter().take(self.rays_per_fan).enumerate() {
            let reading = self.read(ray);
            match reading {
                Reading::Above(p) | Reading::Below(p) => self.keep(base + i, p, ray.origin.into()),
                Reading::Rear(p) => self.rear.push(p),
                Reading::Unknown | Reading::Open => {}
            }
            // the end of the rear plane, from one scan to the next
            match (self.last.get(base + i).copied(), reading) {
                (Some(Reading::Rear(a)), Reading::Below(_)) => self.frontier_sample(&a, ray),
                (Some(Reading::Rear(a)), Reading::Above(b)) => self.foot_sample(&a, &b),
                _ => {}
            }
            // ... and along this scan, either way
            if let Some((before, before_ray)) = previous {
                match (before, reading) {
                    (Reading::Rear(a), Reading::Below(_)) => self.frontier_sample(&a, ray),
                    (Reading::Below(_), Reading::Rear(b)) => self.frontier_sample(&b, &before_ray),
                    (Reading::Rear(a), Reading::Above(b))
                    | (Reading::Above(b), Reading::Rear(a)) => self.foot_sample(&a, &b),
                    (Reading::Above(a), Reading::Open) => self.keep_top(Top {
                        point: a,
                        origin: ray.origin.into(),
                        direction: ray.direction.into(),
                    }),
                    (Reading::Above(a), Reading::Above(b) | Reading::Below(b))
                        if (b - a).xy().norm() > 2.0 * self.config.max_spacing =>
                    {
                        self.keep_top(Top {
                            point: a,
                            origin: ray.origin.into(),
                            direction: ray.direction.into(),
                        })
                    }
                    _ => {}
                }
            }
            if reading != Reading::Unknown {
                if let Some(slot) = self.last.get_mut(base + i) {
                    *slot = reading;
                }
                previous = Some((reading, *ray));
            }
        }
    }

    /// Keep a riser-top candidate, the tops spread along the edge: its roll
    /// is their line's slope, and a head waiting at the riser reads its tops
    /// from the centimetre of edge in front of it.
    fn keep_top(&mut self, top: Top) {
        self.tops.push_spread(top, |t| t.point.xy());
    }

    /// Keep `p`, read by ray `ray`, unless that ray's last kept point is
    /// within the sensor's noise of it; sorted by the last estimate: on its
    /// front plane beyond its edge, on its riser below its front plane (not
    /// a candidate of the front plane: near the corner a band of the riser
    /// and the front plane's near part make a plane of their own), or the rest.
    fn keep(&mut self, ray: usize, p: Vector3<f64>, from: Vector3<f64>) {
        let Some(last) = self.kept.get_mut(ray) else {
            return;
        };
        if (*last - p).norm() < self.config.range_noise {
            return;
        }
        *last = p;
        let q = Weighted { p, w: 1.0, from };
        let tol = self.config.tolerance;
        let Some(k) = self.sorter else {
            self.points.push(q);
            return;
        };
        let on_front = k.front.distance(&p).abs() <= tol;
        if on_front && k.ahead.dot(&(p - k.edge_point)) > tol {
            self.front_points.push(q);
        } else if let EdgePlane::Riser(r) = k.edge
            && r.distance(&p).abs() <= tol
            && k.front.distance(&p) < -tol
        {
            self.riser_points.push_spread(q, |q| q.p.xy());
        } else {
            self.points.push(q);
        }
    }

    /// A wheel's contact with the front plane (world frame).
    pub fn add_contact(&mut self, contact: [f64; 3]) {
        let p = Vector3::from(contact);
        if p.iter().all(|x| x.is_finite()) {
            self.contacts
                .push(Weighted::at(p, self.config.contact_weight));
        }
    }

    fn search(&self, min_inliers: usize, min_spread: f64) -> Search {
        Search {
            tolerance: self.config.tolerance,
            iterations: self.config.iterations,
            min_inliers,
            min_spread,
        }
    }

    /// The present estimate, its `p_front` the point of the edge under the
    /// horizontal point `near`, seen from above (where the last estimate
    /// had it, say);
    /// `None` until the scans show a front plane with its edge or a riser
    /// with its top.
    pub fn estimate(&mut self, near: [f64; 2]) -> Option<Estimate> {
        let noise = self.config.range_noise;
        let tol = self.config.tolerance;
        let near3 = Vector3::new(near[0], near[1], 0.0);
        self.fit_points.clear();
        self.fit_points.extend_from_slice(&self.front_points.items);
        self.fit_points.extend_from_slice(&self.points.items);
        self.fit_points.extend_from_slice(&self.contacts.items);
        let search = self.search(30, 0.02);
        let front = plane::ransac(&self.fit_points, &search, &mut self.rng, |n| {
            n.z.abs() >= COS_MAX_TILT
        })
        .map(upward);
        // the riser: above the rear plane, below the front one
        self.fit_points.clear();
        for q in self.riser_points.items.iter().chain(&self.points.items) {
            if q.p.z > tol && front.is_none_or(|f| f.distance(&q.p) < -tol) {
                self.fit_points.push(*q);
            }
        }
        // its lean is not fitted: perpendicular to the front plane where
        // that is known (as the plants' steps are), else vertical
        let riser = self.riser_plane(front.map_or(Vector3::z(), |f| f.normal));
        // the rear plane ends where its last point lies above the front
        // plane: where a front plane rises through z = 0 beyond the edge, its
        // own points near z = 0 make an end of their own
        self.flat_samples.clear();
        for q in &self.frontier.items {
            if front.is_none_or(|f| q.z - height_at(&f, &q.at) > tol) {
                self.flat_samples.push(*q);
            }
        }
        let rear_end = self.edge_samples_line();
        // the front plane above the rear one at the edge: a step up's riser
        let above = |f: &Plane, e: &EdgePlane| {
            edge_line(f, &e.plane(), &near3).is_some_and(|(p, _)| p.z > 0.0)
        };
        let seen = match (
            riser.map(EdgePlane::Riser),
            rear_end.map(EdgePlane::RearEnd),
        ) {
            (Some(r), Some(d)) => match front {
                Some(f) if !above(&f, &r) => Some(d),
                _ => Some(r),
            },
            (r, d) => r.or(d),
        };
        // a step up too low for points between its planes: its riser's foot,
        // where the front plane's points lie above the rear plane (a step
        // down's lower plane that rises through z = 0 sideways has a "foot"
        // of its own where it climbs out of the tolerance)
        let seen = match (seen, front) {
            (None, Some(f)) if f.point.z > tol => self
                .foot_line(&f)
                .map(EdgePlane::RearEnd)
                .filter(|e| above(&f, e)),
            (seen, _) => seen,
        };
        // no edge may lie across the rear plane, not even the one kept
        // (until it is frozen): the readings may show it wrong later
        let contradicted = |e: &EdgePlane| front.is_some_and(|f| self.contradicted(&f, e, &near3));
        let seen = seen.filter(|e| !contradicted(e));
        if !self.edge_frozen && self.edge_plane.as_ref().is_some_and(contradicted) {
            self.edge_plane = None;
        }
        // the edge does not move: a fit replaces the one kept only where it
        // is surer of it (once the edge is behind the head, what is left of
        // its points and the stray ones beside it fit worse)
        if let Some(new) = seen
            && !self.edge_frozen
            && self
                .edge_plane
                .is_none_or(|old| new.doubt(noise) <= old.doubt(noise))
        {
            self.edge_plane = Some(new);
        }
        let edge = self.edge_plane?;
        let Some(front) = front else {
            return match edge {
                EdgePlane::Riser(r) => self.riser_top(&r, &near3),
                EdgePlane::RearEnd(_) => None,
            };
        };
        let front = self.refit_beyond_edge(&front, &edge, &near3)?;
        let (point, dir) = edge_line(&front, &edge.plane(), &near3)?;
        let terrain = terrain_of(&front.normal, &dir, &point, &(front.point - point))?;
        let height = front.offset_sigma(noise, &point);
        let tilt = Some(front.tilt_sigma(noise));
        let (seen, edge_points) = match edge {
            EdgePlane::Riser(r) if point.z > tol => (Seen::StepUp, r.inliers),
            EdgePlane::RearEnd(e) if point.z < -tol => (Seen::StepDown, e.line.inliers),
            EdgePlane::RearEnd(e) if point.z > tol => (Seen::StepUp, e.line.inliers),
            _ => return None,
        };
        let (edge_sigma, yaw) = edge.sigmas(noise, &point);
        Some(Estimate {
            terrain,
            seen,
            sigma: Uncertainty {
                height,
                tilt,
                edge: edge_sigma,
                yaw,
            },
            front_points: front.inliers,
            edge_points,
        })
    }

    /// Whether the readings on the rear plane contradict the edge `edge`
    /// with the front plane `front`: more than [`REAR_BEYOND_MAX`] of the
    /// last of them lie clear beyond the edge (by [`CLEAR_OF_EDGE`], toward
    /// the front plane's points) and off the front plane. Beyond a true
    /// edge the rear plane has ended; a fit that mixes surfaces puts the
    /// edge across the rear plane.
    fn contradicted(&self, front: &Plane, edge: &EdgePlane, near3: &Vector3<f64>) -> bool {
        let Some((point, dir)) = edge_line(front, &edge.plane(), near3) else {
            return false;
        };
        let tol = self.config.tolerance;
        let across = Vector2::new(-dir.y, dir.x);
        let side = across.dot(&(front.point - point).xy()).signum();
        let beyond = |p: &&Vector3<f64>| {
            side * across.dot(&(*p - point).xy()) > CLEAR_OF_EDGE
                && (height_at(front, &p.xy()) - p.z).abs() > tol
        };
        self.rear.items.iter().filter(beyond).count() > REAR_BEYOND_MAX
    }

    /// The line through the riser foot's samples where the front plane
    /// `front` lies a tolerance above the rear one (its height over the
    /// last rear reading would not do: that reading may lie on the riser's
    /// lowest band).
    fn foot_line(&mut self, front: &Plane) -> Option<SampledLine> {
        let tol = self.config.tolerance;
        self.flat_samples.clear();
        for q in &self.foot.items {
            if height_at(front, &q.at) > tol {
                self.flat_samples.push(*q);
            }
        }
        // a front plane that rises through the tolerance of the rear plane's
        // height with no step has a "foot" of its own where its points leave
        // that band: at the tolerance itself, within the noise
        self.edge_samples_line()
            .filter(|l| height_at(front, &l.line.point) > tol + self.config.range_noise)
    }

    /// The line through the edge samples in `self.flat_samples` (the rear
    /// plane's end, or a riser's foot): each sample lies within half the
    /// largest gap it may bracket, plus the tolerance, of the edge.
    fn edge_samples_line(&mut self) -> Option<SampledLine> {
        let within = self.config.max_spacing / 2.0 + self.config.tolerance;
        self.flat.clear();
        self.flat.extend(self.flat_samples.iter().map(|q| q.at));
        let line = line::ransac(
            &self.flat,
            within,
            self.config.iterations,
            REAR_END_INLIERS,
            0.02,
            &mut self.rng,
            |_, _| true,
        )?;
        let inliers = self.flat_samples.iter().copied();
        Some(SampledLine::of(
            line,
            inliers.filter(|q| line.distance(&q.at).abs() <= within),
        ))
    }

    /// The riser through `self.fit_points`, containing the direction `up`:
    /// a RANSAC line through the points seen along `up`. A riser's points
    /// span a band a few centimetres high and the sensor's noise across it
    /// is of the same order, so the points fix its line but not its lean.
    fn riser_plane(&mut self, up: Vector3<f64>) -> Option<Plane> {
        let a = up
            .cross(&Vector3::x())
            .try_normalize(1e-6)
            .unwrap_or_else(|| up.cross(&Vector3::y()).normalize());
        let b = up.cross(&a);
        self.flat.clear();
        self.flat_from.clear();
        for q in &self.fit_points {
            self.flat.push(Vector2::new(a.dot(&q.p), b.dot(&q.p)));
            self.flat_from
                .push(Vector2::new(a.dot(&q.from), b.dot(&q.from)));
        }
        let tol = self.config.tolerance;
        let (flat, from) = (&self.flat, &self.flat_from);
        let l = line::ransac(
            flat,
            tol,
            self.config.iterations,
            RISER_INLIERS,
            0.01,
            &mut self.rng,
            |l, i| seen_across(l, &flat[i], &from[i]),
        )?;
        let along = a * l.direction.x + b * l.direction.y;
        let normal = along.cross(&up).normalize();
        let point = a * l.point.x + b * l.point.y;
        let inliers = self
            .fit_points
            .iter()
            .filter(|q| normal.dot(&(q.p - point)).abs() <= tol);
        let (count, height) = inliers.fold((0usize, 0.0), |(n, h), q| (n + 1, h + up.dot(&q.p)));
        let point = point + up * (height / count.max(1) as f64);
        Some(Plane {
            point,
            normal,
            // the lean is given, not fitted: no lever arm across the edge
            axes: [along, Vector3::zeros()],
            spread: [l.spread, 1.0],
            rms: l.rms,
            weight: l.inliers as f64,
            inliers: l.inliers,
        })
    }

    /// The front plane fitted again to its inliers that lie beyond the edge
    /// by more than the tolerance: near the edge a riser's points and the
    /// rear plane's are within the tolerance of the front plane too.
    fn refit_beyond_edge(
        &mut self,
        front: &Plane,
        edge: &EdgePlane,
        near3: &Vector3<f64>,
    ) -> Option<Plane> {
        let tol = self.config.tolerance;
        let (point, dir) = edge_line(front, &edge.plane(), near3)?;
        let to_front = front.point - point;
        let ahead = (to_front - dir * dir.dot(&to_front)).try_normalize(1e-9)?;
        self.fit_points.clear();
        let beyond =
            |q: &Weighted| front.distance(&q.p).abs() <= tol && ahead.dot(&(q.p - point)) > tol;
        let all = self.front_points.items.iter().chain(&self.points.items);
        for q in all.chain(&self.contacts.items) {
            if beyond(q) {
                self.fit_points.push(*q);
            }
        }
        let refit = plane::fit(self.fit_points.iter().copied()).map(upward)?;
        self.sorter = Some(Sorter {
            front: refit,
            edge_point: point,
            ahead,
            edge: *edge,
        });
        (refit.inliers >= 30 && refit.spread[1] >= 0.02 && refit.normal.z >= COS_MAX_TILT)
            .then_some(refit)
    }

    /// The estimate from a riser and its top alone (the front plane out of sight).
    fn riser_top(&mut self, riser: &Plane, near3: &Vector3<f64>) -> Option<Estimate> {
        let tol = self.config.tolerance;
        self.top_points.clear();
        for top in &self.tops.items {
            if riser.distance(&top.point).abs() > tol {
                continue;
            }
            // where the ray over the top crosses the riser: the corner is between
            let along = riser.normal.dot(&top.direction);
            if along.abs() < 1e-6 {
                continue;
            }
            let s = riser.normal.dot(&(riser.point - top.origin)) / along;
            let over = top.origin + top.direction * s;
            let gap = (over - top.point).norm();
            if s > 0.0 && gap <= self.config.max_spacing {
                // a sample's variance: uniform over the gap, and the reading's noise
                let var = gap * gap / 12.0 + self.config.range_noise.powi(2);
                self.top_points.push(Weighted {
                    p: (over + top.point) / 2.0,
                    w: self.config.range_noise.powi(2) / var,
                    from: top.origin,
                });
            }
        }
        if self.top_points.len() < 3 {
            return None;
        }
        // the edge: the tops' principal direction within the riser plane
        let sum_w: f64 = self.top_points.iter().map(|q| q.w).sum();
        let centroid = self
            .top_points
            .iter()
            .map(|q| q.p * q.w)
            .sum::<Vector3<f64>>()
            / sum_w;
        let mut scatter = Matrix3::zeros();
        for q in &self.top_points {
            let d = q.p - centroid;
            scatter += d * d.transpose() * q.w;
        }
        scatter /= sum_w;
        let eigen = nalgebra::SymmetricEigen::new(scatter);
        let k = eigen.eigenvalues.imax();
        let spread = eigen.eigenvalues[k].max(0.0).sqrt();
        if spread < 0.01 {
            return None;
        }
        let mut dir: Vector3<f64> = eigen.eigenvectors.column(k).into_owned();
        dir -= riser.normal * riser.normal.dot(&dir);
        let dir = dir.try_normalize(1e-9)?;
        let on_line = centroid - riser.normal * riser.distance(&centroid);
        // the point under `near3` seen from above (see `edge_line`)
        let level = Vector3::new(dir.x, dir.y, 0.0);
        let point = on_line + dir * (level.dot(&(near3 - on_line)) / level.dot(&dir).max(1e-9));
        // the front plane through the edge, its x_f axis horizontal, away from the sensor
        let mut x_f = dir.cross(&Vector3::z()).try_normalize(1e-9)?;
        if x_f.dot(&(point - self.sensor_at)) < 0.0 {
            x_f = -x_f;
        }
        let mut normal = x_f.cross(&dir);
        if normal.z < 0.0 {
            normal = -normal;
        }
        let terrain = terrain_of(&normal, &dir, &point, &x_f)?;
        let rms = (self
            .top_points
            .iter()
            .map(|q| {
                let d = q.p - on_line;
                (d - dir * dir.dot(&d)).norm_squared() * q.w
            })
            .sum::<f64>()
            / sum_w)
            .sqrt()
            .max(self.config.range_noise);
        let n = sum_w;
        let arm = dir.dot(&(point - centroid));
        let angle = rms / (spread * n.sqrt());
        Some(Estimate {
            terrain,
            seen: Seen::RiserTop,
            sigma: Uncertainty {
                height: ((rms / n.sqrt()).powi(2) + (arm * angle).powi(2)).sqrt(),
                tilt: None,
                edge: riser.offset_sigma(self.config.range_noise, &point),
                yaw: riser.turn_sigma(self.config.range_noise, &Vector3::z()),
            },
            front_points: 0,
            edge_points: self.top_points.len(),
        })
    }
}

/// The height of the (not vertical) plane `p` above the horizontal point `q`.
fn height_at(p: &Plane, q: &Vector2<f64>) -> f64 {
    let n = p.normal;
    p.point.z - (n.x * (q.x - p.point.x) + n.y * (q.y - p.point.y)) / n.z
}

/// The plane with its normal upward.
fn upward(mut p: Plane) -> Plane {
    if p.normal.z < 0.0 {
        p.normal = -p.normal;
    }
    p
}

/// The line where `front` meets `edge_plane`: its point under `near` (seen from above)
/// and its direction (`None` where the planes are nearly parallel).
fn edge_line(
    front: &Plane,
    edge_plane: &Plane,
    near: &Vector3<f64>,
) -> Option<(Vector3<f64>, Vector3<f64>)> {
    let dir = front.normal.cross(&edge_plane.normal).try_normalize(1e-6)?;
    // nearest seen from above: `near` has no height, and the nearest point
    // in space would slide along a rolled edge toward where it meets z = 0
    let level = Vector3::new(dir.x, dir.y, 0.0);
    let a = Matrix3::from_rows(&[
        front.normal.transpose(),
        edge_plane.normal.transpose(),
        level.transpose(),
    ]);
    let b = Vector3::new(
        front.normal.dot(&front.point),
        edge_plane.normal.dot(&edge_plane.point),
        level.dot(near),
    );
    Some((a.lu().solve(&b)?, dir))
}

/// The terrain whose front plane has the (upward) `normal`, whose edge runs
/// along `dir` through `point`, the front plane lying toward `ahead` of it:
/// `R_f = [y_f x n_f, y_f, n_f]` in `Rz(yaw) Ry(pitch) Rx(roll)` angles (1).
fn terrain_of(
    normal: &Vector3<f64>,
    dir: &Vector3<f64>,
    point: &Vector3<f64>,
    ahead: &Vector3<f64>,
) -> Option<Terrain> {
    let mut y_f = (dir - normal * normal.dot(dir)).try_normalize(1e-9)?;
    let mut x_f = y_f.cross(normal);
    if x_f.dot(ahead) < 0.0 {
        y_f = -y_f;
        x_f = -x_f;
    }
    let r = Matrix3::from_columns(&[x_f, y_f, *normal]);
    let pitch = (-r[(2, 0)]).clamp(-1.0, 1.0).asin();
    let roll = r[(2, 1)].atan2(r[(2, 2)]);
    let yaw = r[(1, 0)].atan2(r[(0, 0)]);
    let terrain = Terrain {
        p_front: (*point).into(),
        theta_front: [roll, pitch, yaw],
    };
    terrain.check().is_ok().then_some(terrain)
}
