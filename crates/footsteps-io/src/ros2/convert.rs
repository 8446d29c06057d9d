//! Conversions between the ROS 2 messages and footsteps' own types. Conversions *to*
//! footsteps check what footsteps relies on (finite values, sizes that agree) and fail
//! with [`Ros2Error::Invalid`] naming the field.

use super::RosMessage;
use super::error::Ros2Error;
use super::msgs::geometry_msgs::{
    Covariance, Point, Pose, PoseStamped, PoseWithCovariance, PoseWithCovarianceStamped,
    Quaternion, Transform, TransformStamped, Twist, TwistStamped, TwistWithCovariance, Vector3,
};
use super::msgs::nav_msgs::{Odometry, Path};
use super::msgs::sensor_msgs::{CameraInfo, CompressedImage, Image, LaserScan};
use super::msgs::std_msgs::{ColorRGBA, Header};
use super::msgs::tf2_msgs::TFMessage;
use super::msgs::visualization_msgs::{Marker, MarkerArray};
use footsteps_core as core;
use footsteps_core::{
    CameraFrame, CameraIntrinsics, DepthImage, PersonObservations, Point2, Pose2, RgbImage,
    Timestamp, TrackedPerson,
};

fn invalid<T: RosMessage>(field: &'static str, reason: impl Into<String>) -> Ros2Error {
    Ros2Error::Invalid {
        type_name: T::TYPE_NAME,
        field,
        reason: reason.into(),
    }
}

impl Quaternion {
    /// A rotation by `yaw` about z.
    pub fn from_yaw(yaw: f64) -> Self {
        let (s, c) = (0.5 * yaw).sin_cos();
        Self {
            x: 0.0,
            y: 0.0,
            z: s,
            w: c,
        }
    }

    /// The yaw (rad) of the rotated x axis, or `None` for a zero or non-finite quaternion.
    pub fn yaw(&self) -> Option<f64> {
        let q = crate::ros1::Quaternion::new(self.x, self.y, self.z, self.w).normalized()?;
        Some(q.yaw())
    }

    /// The rotation of an orthonormal row-major matrix (Shepperd's method, stable for
    /// every rotation).
    pub fn from_rotation(r: &[[f64; 3]; 3]) -> Self {
        let trace = r[0][0] + r[1][1] + r[2][2];
        let (x, y, z, w) = if trace > 0.0 {
            let s = 2.0 * (trace + 1.0).sqrt();
            (
                (r[2][1] - r[1][2]) / s,
                (r[0][2] - r[2][0]) / s,
                (r[1][0] - r[0][1]) / s,
                0.25 * s,
            )
        } else if r[0][0] > r[1][1] && r[0][0] > r[2][2] {
            let s = 2.0 * (1.0 + r[0][0] - r[1][1] - r[2][2]).sqrt();
            (
                0.25 * s,
                (r[0][1] + r[1][0]) / s,
                (r[0][2] + r[2][0]) / s,
                (r[2][1] - r[1][2]) / s,
            )
        } else if r[1][1] > r[2][2] {
            let s = 2.0 * (1.0 + r[1][1] - r[0][0] - r[2][2]).sqrt();
            (
                (r[0][1] + r[1][0]) / s,
                0.25 * s,
                (r[1][2] + r[2][1]) / s,
                (r[0][2] - r[2][0]) / s,
            )
        } else {
            let s = 2.0 * (1.0 + r[2][2] - r[0][0] - r[1][1]).sqrt();
            (
                (r[0][2] + r[2][0]) / s,
                (r[1][2] + r[2][1]) / s,
                0.25 * s,
                (r[1][0] - r[0][1]) / s,
            )
        };
        Self { x, y, z, w }
    }

    /// The row-major rotation matrix of the normalised quaternion, or `None` for a zero
    /// or non-finite one.
    pub fn to_rotation(&self) -> Option<[[f64; 3]; 3]> {
        let n = (self.x * self.x + self.y * self.y + self.z * self.z + self.w * self.w).sqrt();
        if !(n.is_finite() && n > 1e-9) {
            return None;
        }
        let (x, y, z, w) = (self.x / n, self.y / n, self.z / n, self.w / n);
        Some([
            [
                1.0 - 2.0 * (y * y + z * z),
                2.0 * (x * y - z * w),
                2.0 * (x * z + y * w),
            ],
            [
                2.0 * (x * y + z * w),
                1.0 - 2.0 * (x * x + z * z),
                2.0 * (y * z - x * w),
            ],
            [
                2.0 * (x * z - y * w),
                2.0 * (y * z + x * w),
                1.0 - 2.0 * (x * x + y * y),
            ],
        ])
    }
}

impl Transform {
    /// The transform of a footsteps isometry (`parent_from_child`).
    pub fn from_isometry(iso: &core::Isometry3) -> Self {
        let t = iso.translation;
        Self {
            translation: Vector3 {
                x: t[0],
                y: t[1],
                z: t[2],
            },
            rotation: Quaternion::from_rotation(&iso.rotation),
        }
    }

    /// The isometry (`parent_from_child`); a non-finite translation or a zero or
    /// non-finite rotation is an error.
    pub fn to_isometry(&self) -> Result<core::Isometry3, Ros2Error> {
        let v = self.translation;
        if !(v.x.is_finite() && v.y.is_finite() && v.z.is_finite()) {
            return Err(invalid::<Transform>(
                "translation",
                format!("{v:?} is not finite"),
            ));
        }
        let rotation = self.rotation.to_rotation().ok_or_else(|| {
            invalid::<Transform>("rotation", format!("{:?} is no rotation", self.rotation))
        })?;
        Ok(core::Isometry3 {
            rotation,
            translation: [v.x, v.y, v.z],
        })
    }
}

impl TwistStamped {
    /// A stamped unicycle command in `frame_id` (the base's frame).
    pub fn from_core(stamp: Timestamp, frame_id: &str, twist: core::Twist) -> Self {
        Self {
            header: Header::new(stamp, frame_id),
            twist: Twist::from_core(twist),
        }
    }
}

impl Pose {
    /// A planar pose at z = 0.
    pub fn from_pose2(pose: Pose2) -> Self {
        Self {
            position: Point {
                x: pose.x,
                y: pose.y,
                z: 0.0,
            },
            orientation: Quaternion::from_yaw(pose.theta),
        }
    }

    /// The planar part (x, y, yaw).
    pub fn to_pose2(&self) -> Result<Pose2, Ros2Error> {
        let yaw = self.orientation.yaw().ok_or_else(|| {
            invalid::<Pose>(
                "orientation",
                format!("{:?} has no direction", self.orientation),
            )
        })?;
        let p = Pose2::new(self.position.x, self.position.y, yaw);
        if !p.is_finite() {
            return Err(invalid::<Pose>(
                "position",
                format!("{:?} is not finite", self.position),
            ));
        }
        Ok(p)
    }
}

impl PoseStamped {
    /// A stamped planar pose.
    pub fn from_pose2(stamp: Timestamp, frame_id: &str, pose: Pose2) -> Self {
        Self {
            header: Header::new(stamp, frame_id),
            pose: Pose::from_pose2(pose),
        }
    }
}

/// Places a planar (x, y, θ) covariance into the 6×6 (x, y, z, rx, ry, rz) layout.
pub fn covariance_from_planar(c: &[[f64; 3]; 3]) -> Covariance {
    let idx = [0, 1, 5];
    let mut out = [0.0; 36];
    for (i, &a) in idx.iter().enumerate() {
        for (j, &b) in idx.iter().enumerate() {
            out[a * 6 + b] = c[i][j];
        }
    }
    Covariance(out)
}

/// The planar (x, y, θ) block of a 6×6 covariance.
pub fn planar_from_covariance(c: &Covariance) -> [[f64; 3]; 3] {
    let idx = [0, 1, 5];
    let mut out = [[0.0; 3]; 3];
    for (i, &a) in idx.iter().enumerate() {
        for (j, &b) in idx.iter().enumerate() {
            out[i][j] = c.0[a * 6 + b];
        }
    }
    out
}

impl PoseWithCovarianceStamped {
    /// A planar pose with its (x, y, θ) covariance.
    pub fn from_pose2(
        stamp: Timestamp,
        frame_id: &str,
        pose: Pose2,
        covariance: &[[f64; 3]; 3],
    ) -> Self {
        Self {
            header: Header::new(stamp, frame_id),
            pose: PoseWithCovariance {
                pose: Pose::from_pose2(pose),
                covariance: covariance_from_planar(covariance),
            },
        }
    }

    /// A position estimate with its 2×2 covariance (m²), e.g. the leader's; the heading
    /// is `heading` (rad) and its variance is left 0.
    pub fn from_position(
        stamp: Timestamp,
        frame_id: &str,
        position: Point2,
        heading: f64,
        covariance: &[[f64; 2]; 2],
    ) -> Self {
        let c = [
            [covariance[0][0], covariance[0][1], 0.0],
            [covariance[1][0], covariance[1][1], 0.0],
            [0.0, 0.0, 0.0],
        ];
        Self::from_pose2(stamp, frame_id, Pose2::from_point(position, heading), &c)
    }
}

impl Twist {
    /// A unicycle twist: `linear.x = v`, `angular.z = ω`.
    pub fn from_core(t: core::Twist) -> Self {
        Self {
            linear: Vector3 {
                x: t.v,
                y: 0.0,
                z: 0.0,
            },
            angular: Vector3 {
                x: 0.0,
                y: 0.0,
                z: t.omega,
            },
        }
    }

    /// The unicycle part (`linear.x`, `angular.z`); other components are ignored.
    pub fn to_core(&self) -> Result<core::Twist, Ros2Error> {
        let t = core::Twist::new(self.linear.x, self.angular.z);
        if !t.is_finite() {
            return Err(invalid::<Twist>(
                "linear.x/angular.z",
                format!("{t:?} is not finite"),
            ));
        }
        Ok(t)
    }
}

impl LaserScan {
    /// A ROS scan from a footsteps scan in LIDAR frame `frame_id`.
    pub fn from_core(scan: &core::LaserScan, frame_id: &str) -> Self {
        Self {
            header: Header::new(scan.stamp, frame_id),
            angle_min: scan.angle_min as f32,
            angle_max: scan.angle(scan.len().saturating_sub(1)) as f32,
            angle_increment: scan.angle_increment as f32,
            time_increment: 0.0,
            scan_time: 0.0,
            range_min: scan.range_min as f32,
            range_max: scan.range_max as f32,
            ranges: scan.ranges.clone(),
            intensities: Vec::new(),
        }
    }

    /// The footsteps scan, validated.
    pub fn to_core(&self) -> Result<core::LaserScan, Ros2Error> {
        let scan = core::LaserScan {
            stamp: self.header.timestamp(),
            angle_min: self.angle_min as f64,
            angle_increment: self.angle_increment as f64,
            range_min: self.range_min as f64,
            range_max: self.range_max as f64,
            ranges: self.ranges.clone(),
        };
        scan.validate()
            .map_err(|e| invalid::<LaserScan>("header fields", e.to_string()))?;
        Ok(scan)
    }
}

impl Odometry {
    /// ROS odometry from footsteps odometry (`pose` is `frame_id_from_child_frame_id`).
    pub fn from_core(o: &core::Odometry, frame_id: &str, child_frame_id: &str) -> Self {
        let mut twist_cov = [0.0; 36];
        twist_cov[0] = o.twist_covariance[0][0];
        twist_cov[5] = o.twist_covariance[0][1];
        twist_cov[30] = o.twist_covariance[1][0];
        twist_cov[35] = o.twist_covariance[1][1];
        Self {
            header: Header::new(o.stamp, frame_id),
            child_frame_id: child_frame_id.to_owned(),
            pose: PoseWithCovariance {
                pose: Pose::from_pose2(o.pose),
                covariance: covariance_from_planar(&o.pose_covariance),
            },
            twist: TwistWithCovariance {
                twist: Twist::from_core(o.twist),
                covariance: Covariance(twist_cov),
            },
        }
    }

    /// The footsteps odometry (planar pose, unicycle twist and their covariances).
    pub fn to_core(&self) -> Result<core::Odometry, Ros2Error> {
        let pose = self
            .pose
            .pose
            .to_pose2()
            .map_err(|e| invalid::<Odometry>("pose.pose", e.to_string()))?;
        let twist = self
            .twist
            .twist
            .to_core()
            .map_err(|e| invalid::<Odometry>("twist.twist", e.to_string()))?;
        let mut o = core::Odometry::new(self.header.timestamp(), pose, twist);
        o.pose_covariance = planar_from_covariance(&self.pose.covariance);
        let c = &self.twist.covariance.0;
        o.twist_covariance = [[c[0], c[5]], [c[30], c[35]]];
        Ok(o)
    }
}

impl Path {
    /// A path through planar poses.
    pub fn from_poses(stamp: Timestamp, frame_id: &str, poses: &[Pose2]) -> Self {
        Self {
            header: Header::new(stamp, frame_id),
            poses: poses
                .iter()
                .map(|p| PoseStamped::from_pose2(stamp, frame_id, *p))
                .collect(),
        }
    }

    /// A path through points, each heading toward the next (the last keeps the previous
    /// heading).
    pub fn from_points(stamp: Timestamp, frame_id: &str, points: &[Point2]) -> Self {
        let mut heading = 0.0;
        let poses: Vec<Pose2> = points
            .iter()
            .enumerate()
            .map(|(i, p)| {
                if let Some(next) = points.get(i + 1)
                    && next.distance(*p) > 0.0
                {
                    heading = (*next - *p).angle();
                }
                Pose2::from_point(*p, heading)
            })
            .collect();
        Self::from_poses(stamp, frame_id, &poses)
    }

    /// The planar poses.
    pub fn to_poses(&self) -> Result<Vec<Pose2>, Ros2Error> {
        self.poses.iter().map(|p| p.pose.to_pose2()).collect()
    }
}

impl TFMessage {
    /// One planar transform `parent_from_child`.
    pub fn from_pose2(
        stamp: Timestamp,
        parent: &str,
        child: &str,
        parent_from_child: Pose2,
    ) -> Self {
        let pose = Pose::from_pose2(parent_from_child);
        Self {
            transforms: vec![TransformStamped {
                header: Header::new(stamp, parent),
                child_frame_id: child.to_owned(),
                transform: Transform {
                    translation: Vector3 {
                        x: pose.position.x,
                        y: pose.position.y,
                        z: 0.0,
                    },
                    rotation: pose.orientation,
                },
            }],
        }
    }
}

impl CameraInfo {
    /// Calibration of an undistorted pinhole camera.
    pub fn from_intrinsics(stamp: Timestamp, frame_id: &str, k: &CameraIntrinsics) -> Self {
        Self {
            header: Header::new(stamp, frame_id),
            height: k.height_px,
            width: k.width_px,
            distortion_model: "plumb_bob".into(),
            d: vec![0.0; 5],
            k: [k.fx, 0.0, k.cx, 0.0, k.fy, k.cy, 0.0, 0.0, 1.0],
            r: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
            p: [
                k.fx, 0.0, k.cx, 0.0, 0.0, k.fy, k.cy, 0.0, 0.0, 0.0, 1.0, 0.0,
            ],
            ..Self::default()
        }
    }

    /// The pinhole intrinsics from `k` (distortion is ignored: footsteps expects rectified
    /// streams), validated.
    pub fn to_intrinsics(&self) -> Result<CameraIntrinsics, Ros2Error> {
        let k = CameraIntrinsics {
            width_px: self.width,
            height_px: self.height,
            fx: self.k[0],
            fy: self.k[4],
            cx: self.k[2],
            cy: self.k[5],
        };
        k.validate()
            .map_err(|e| invalid::<CameraInfo>("k", e.to_string()))?;
        Ok(k)
    }
}

/// Maps one pixel's bytes to RGB.
type PixelOrder = fn(&[u8]) -> [u8; 3];

impl Image {
    /// An `rgb8` image.
    pub fn from_rgb(stamp: Timestamp, frame_id: &str, rgb: &RgbImage) -> Self {
        Self {
            header: Header::new(stamp, frame_id),
            height: rgb.height(),
            width: rgb.width(),
            encoding: "rgb8".into(),
            is_bigendian: 0,
            step: rgb.width() * 3,
            data: rgb.as_raw().clone(),
        }
    }

    /// A `32FC1` depth image (m, 0 or NaN = no data).
    pub fn from_depth(stamp: Timestamp, frame_id: &str, depth: &DepthImage) -> Self {
        Self {
            header: Header::new(stamp, frame_id),
            height: depth.height_px,
            width: depth.width_px,
            encoding: "32FC1".into(),
            is_bigendian: 0,
            step: depth.width_px * 4,
            data: depth.depth_m.iter().flat_map(|d| d.to_le_bytes()).collect(),
        }
    }

    /// Checks that `step` and `data` hold `height` rows of `width × bytes_per_pixel`.
    fn check_layout(&self, bytes_per_pixel: usize) -> Result<(), Ros2Error> {
        let row = self.width as usize * bytes_per_pixel;
        if (self.step as usize) < row {
            return Err(invalid::<Image>(
                "step",
                format!(
                    "{} bytes is less than width {} × {bytes_per_pixel}",
                    self.step, self.width
                ),
            ));
        }
        let needed = self.step as usize * self.height as usize;
        if self.data.len() < needed {
            return Err(invalid::<Image>(
                "data",
                format!(
                    "{} bytes, {}x{} `{}` with step {} needs {needed}",
                    self.data.len(),
                    self.width,
                    self.height,
                    self.encoding,
                    self.step
                ),
            ));
        }
        Ok(())
    }

    /// The row-major pixels of row `y`, `width × bpp` bytes.
    fn row(&self, y: u32, bytes_per_pixel: usize) -> &[u8] {
        let start = y as usize * self.step as usize;
        &self.data[start..start + self.width as usize * bytes_per_pixel]
    }

    /// The colour image (`rgb8`, `bgr8` or `mono8`).
    pub fn to_rgb(&self) -> Result<RgbImage, Ros2Error> {
        let (bpp, order): (usize, PixelOrder) = match self.encoding.as_str() {
            "rgb8" => (3, |p| [p[0], p[1], p[2]]),
            "bgr8" => (3, |p| [p[2], p[1], p[0]]),
            "mono8" => (1, |p| [p[0], p[0], p[0]]),
            other => {
                return Err(invalid::<Image>(
                    "encoding",
                    format!("`{other}` is not rgb8, bgr8 or mono8"),
                ));
            }
        };
        self.check_layout(bpp)?;
        let mut raw = Vec::with_capacity(self.width as usize * self.height as usize * 3);
        for y in 0..self.height {
            self.row(y, bpp)
                .chunks_exact(bpp)
                .for_each(|p| raw.extend_from_slice(&order(p)));
        }
        RgbImage::from_raw(self.width, self.height, raw)
            .ok_or_else(|| invalid::<Image>("data", "size mismatch"))
    }

    /// The depth image in metres (`32FC1` in m, or `16UC1` in mm, 0 = no data).
    pub fn to_depth(&self) -> Result<DepthImage, Ros2Error> {
        let big = self.is_bigendian != 0;
        let bpp = match self.encoding.as_str() {
            "32FC1" => 4,
            "16UC1" | "mono16" => 2,
            other => {
                return Err(invalid::<Image>(
                    "encoding",
                    format!("`{other}` is not a depth encoding (32FC1, 16UC1)"),
                ));
            }
        };
        // Checked before allocating: the header's sizes are untrusted until data backs them.
        self.check_layout(bpp)?;
        let mut depth_m = Vec::with_capacity(self.width as usize * self.height as usize);
        for y in 0..self.height {
            for p in self.row(y, bpp).chunks_exact(bpp) {
                depth_m.push(match (bpp, big) {
                    (4, false) => f32::from_le_bytes([p[0], p[1], p[2], p[3]]),
                    (4, true) => f32::from_be_bytes([p[0], p[1], p[2], p[3]]),
                    (_, false) => u16::from_le_bytes([p[0], p[1]]) as f32 * 1e-3,
                    (_, true) => u16::from_be_bytes([p[0], p[1]]) as f32 * 1e-3,
                });
            }
        }
        Ok(DepthImage {
            width_px: self.width,
            height_px: self.height,
            depth_m,
        })
    }
}

impl CompressedImage {
    /// Decodes a `jpeg` or `png` payload (refused by its header when it claims more than
    /// [`footsteps_core::image_decode::MAX_IMAGE_PIXELS`]).
    pub fn to_rgb(&self) -> Result<RgbImage, Ros2Error> {
        footsteps_core::image_decode::decode_rgb(&self.data).map_err(|e| {
            invalid::<CompressedImage>(
                "data",
                format!("`{}` payload does not decode: {e}", self.format),
            )
        })
    }
}

/// A camera frame from colour, aligned depth and calibration, checking that all three
/// agree in size (an image that disagrees with its CameraInfo is an error, not a crop).
pub fn camera_frame(
    rgb: &Image,
    depth: &Image,
    info: &CameraInfo,
) -> Result<CameraFrame, Ros2Error> {
    let intrinsics = info.to_intrinsics()?;
    for (name, img) in [("rgb", rgb), ("depth", depth)] {
        if (img.width, img.height) != (info.width, info.height) {
            return Err(Ros2Error::Invalid {
                type_name: Image::TYPE_NAME,
                field: if name == "rgb" {
                    "width/height (colour)"
                } else {
                    "width/height (depth)"
                },
                reason: format!(
                    "{name} image is {}x{} but its CameraInfo says {}x{}",
                    img.width, img.height, info.width, info.height
                ),
            });
        }
    }
    let frame = CameraFrame {
        stamp: rgb.header.timestamp(),
        rgb: rgb.to_rgb()?,
        depth: depth.to_depth()?,
        intrinsics,
    };
    frame
        .validate()
        .map_err(|e| invalid::<Image>("frame", e.to_string()))?;
    Ok(frame)
}

impl MarkerArray {
    /// The people boxes of one camera frame as closed line strips in the camera's
    /// optical frame `frame_id`, each drawn at the person's depth (1 m when unknown) so
    /// they appear in a 3D view where the people are. The leader's box is green, the
    /// others grey. A leading `DELETEALL` marker clears the previous frame's boxes.
    pub fn from_person_boxes(
        people: &PersonObservations,
        frame_id: &str,
        leader: Option<usize>,
    ) -> Self {
        let header = Header::new(people.stamp, frame_id);
        let mut markers = vec![Marker {
            header: header.clone(),
            ns: "people".into(),
            action: Marker::DELETEALL,
            ..Marker::default()
        }];
        for (i, obs) in people.observations.iter().enumerate() {
            let z = obs
                .depth_m
                .filter(|d| d.is_finite() && *d > 0.0)
                .unwrap_or(1.0);
            let b = obs.bbox;
            let corners = [
                (b.x, b.y),
                (b.x + b.w, b.y),
                (b.x + b.w, b.y + b.h),
                (b.x, b.y + b.h),
                (b.x, b.y),
            ];
            let points = corners
                .iter()
                .map(|&(u, v)| {
                    let p = people.intrinsics.unproject(u, v, z);
                    Point {
                        x: p.x,
                        y: p.y,
                        z: p.z,
                    }
                })
                .collect();
            let is_leader = leader == Some(i);
            markers.push(Marker {
                header: header.clone(),
                ns: "people".into(),
                id: i as i32,
                marker_type: Marker::LINE_STRIP,
                action: Marker::ADD,
                scale: Vector3 {
                    x: 0.02,
                    y: 0.0,
                    z: 0.0,
                },
                color: if is_leader {
                    ColorRGBA::new(0.1, 0.9, 0.2, 1.0)
                } else {
                    ColorRGBA::new(0.6, 0.6, 0.6, 0.8)
                },
                points,
                text: format!("score {:.2}", obs.score),
                ..Marker::default()
            });
        }
        Self { markers }
    }

    /// The tracked people of one step in the fixed frame `frame_id`: per track a body-sized
    /// cylinder (the leader's orange, confirmed ones grey, tentative ones faint), an arrow of
    /// its velocity over one second, and its id with its leader belief above it; the
    /// markers' ids are the track's (cylinder 3·id, arrow 3·id + 1, text 3·id + 2). A
    /// leading `DELETEALL` marker clears the tracks that are gone.
    pub fn from_tracked_people(stamp: Timestamp, frame_id: &str, people: &[TrackedPerson]) -> Self {
        let header = Header::new(stamp, frame_id);
        let mut markers = vec![Marker {
            header: header.clone(),
            ns: "tracked_people".into(),
            action: Marker::DELETEALL,
            ..Marker::default()
        }];
        let at = |p: Point2, z: f64| Point { x: p.x, y: p.y, z };
        for person in people {
            let base = (person.id % (i32::MAX as u64 / 3)) as i32 * 3;
            let color = if person.is_leader {
                ColorRGBA::new(1.0, 0.55, 0.0, 0.8)
            } else if person.confirmed {
                ColorRGBA::new(0.6, 0.6, 0.7, 0.6)
            } else {
                ColorRGBA::new(0.6, 0.6, 0.7, 0.25)
            };
            let body = Marker {
                header: header.clone(),
                ns: "tracked_people".into(),
                id: base,
                marker_type: Marker::CYLINDER,
                action: Marker::ADD,
                pose: Pose {
                    position: at(person.position, 0.9),
                    ..Pose::default()
                },
                scale: Vector3 {
                    x: 0.5,
                    y: 0.5,
                    z: 1.8,
                },
                color,
                ..Marker::default()
            };
            let arrow = Marker {
                header: header.clone(),
                ns: "tracked_people".into(),
                id: base + 1,
                marker_type: Marker::ARROW,
                action: Marker::ADD,
                scale: Vector3 {
                    x: 0.05,
                    y: 0.1,
                    z: 0.1,
                },
                color,
                points: vec![
                    at(person.position, 1.0),
                    at(person.position + person.velocity, 1.0),
                ],
                ..Marker::default()
            };
            let label = Marker {
                header: header.clone(),
                ns: "tracked_people".into(),
                id: base + 2,
                marker_type: Marker::TEXT_VIEW_FACING,
                action: Marker::ADD,
                pose: Pose {
                    position: at(person.position, 2.0),
                    ..Pose::default()
                },
                scale: Vector3 {
                    x: 0.0,
                    y: 0.0,
                    z: 0.2,
                },
                color: ColorRGBA::new(1.0, 1.0, 1.0, 1.0),
                text: format!("{} ({:.2})", person.id, person.leader_probability),
                ..Marker::default()
            };
            markers.extend([body, arrow, label]);
        }
        Self { markers }
    }
}
