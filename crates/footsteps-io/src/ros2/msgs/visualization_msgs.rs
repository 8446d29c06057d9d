//! `visualization_msgs`: markers (the Humble-and-later layout, with textures and mesh files).

use super::builtin_interfaces::Duration;
use super::geometry_msgs::{Point, Pose, Vector3};
use super::ros_message;
use super::sensor_msgs::CompressedImage;
use super::std_msgs::{ColorRGBA, Header};
use serde::{Deserialize, Serialize};

/// `visualization_msgs/UVCoordinate`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct UVCoordinate {
    /// u in [0, 1].
    pub u: f32,
    /// v in [0, 1].
    pub v: f32,
}
ros_message!(UVCoordinate, "visualization_msgs/msg/UVCoordinate");

/// `visualization_msgs/MeshFile`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct MeshFile {
    /// File name (its extension tells the format).
    pub filename: String,
    /// File contents.
    pub data: Vec<u8>,
}
ros_message!(MeshFile, "visualization_msgs/msg/MeshFile");

/// `visualization_msgs/Marker`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Marker {
    /// Stamp and frame.
    pub header: Header,
    /// Namespace; (ns, id) identifies a marker.
    pub ns: String,
    /// Id within the namespace.
    pub id: i32,
    /// Shape: one of the `Marker::*` type constants.
    #[serde(rename = "type")]
    pub marker_type: i32,
    /// `Marker::ADD`, `DELETE` or `DELETEALL`.
    pub action: i32,
    /// Pose in the header frame.
    pub pose: Pose,
    /// Size (m); for line strips `scale.x` is the line width.
    pub scale: Vector3,
    /// Colour.
    pub color: ColorRGBA,
    /// How long the marker lives (0 = forever).
    pub lifetime: Duration,
    /// Whether it moves with its frame.
    pub frame_locked: bool,
    /// Points of list and strip types.
    pub points: Vec<Point>,
    /// Per-point colours (empty = use `color`).
    pub colors: Vec<ColorRGBA>,
    /// Texture resource URI.
    pub texture_resource: String,
    /// Embedded texture.
    pub texture: CompressedImage,
    /// Texture coordinates.
    pub uv_coordinates: Vec<UVCoordinate>,
    /// Text of `TEXT_VIEW_FACING` markers.
    pub text: String,
    /// Mesh URI of `MESH_RESOURCE` markers.
    pub mesh_resource: String,
    /// Embedded mesh.
    pub mesh_file: MeshFile,
    /// Whether to use the mesh's own materials.
    pub mesh_use_embedded_materials: bool,
}
ros_message!(Marker, "visualization_msgs/msg/Marker");

impl Marker {
    /// An arrow.
    pub const ARROW: i32 = 0;
    /// A box.
    pub const CUBE: i32 = 1;
    /// A sphere (or ellipsoid).
    pub const SPHERE: i32 = 2;
    /// A cylinder.
    pub const CYLINDER: i32 = 3;
    /// A polyline through `points`.
    pub const LINE_STRIP: i32 = 4;
    /// Line segments between point pairs.
    pub const LINE_LIST: i32 = 5;
    /// Camera-facing text.
    pub const TEXT_VIEW_FACING: i32 = 9;
    /// Action: add or modify.
    pub const ADD: i32 = 0;
    /// Action: delete this marker.
    pub const DELETE: i32 = 2;
    /// Action: delete all markers.
    pub const DELETEALL: i32 = 3;
}

/// `visualization_msgs/MarkerArray`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct MarkerArray {
    /// The markers.
    pub markers: Vec<Marker>,
}
ros_message!(MarkerArray, "visualization_msgs/msg/MarkerArray");
