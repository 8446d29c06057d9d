//! Reading MCAP files with ROS 2 (CDR) messages: channel listing, typed reads of one
//! topic, and a time-ordered stream of every known message type.

use super::error::McapLogError;
use crate::ros2::msgs::geometry_msgs::{PoseStamped, PoseWithCovarianceStamped, Twist};
use crate::ros2::msgs::nav_msgs::{Odometry, Path as PathMsg};
use crate::ros2::msgs::sensor_msgs::{CameraInfo, CompressedImage, Image, LaserScan};
use crate::ros2::msgs::std_msgs::{BoolMsg, StringMsg};
use crate::ros2::msgs::tf2_msgs::TFMessage;
use crate::ros2::msgs::visualization_msgs::MarkerArray;
use crate::ros2::{self, Ros2Error, RosMessage};
use footsteps_core::Timestamp;
use serde::de::DeserializeOwned;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// One channel of an MCAP file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ChannelInfo {
    /// Channel id.
    pub id: u16,
    /// Topic.
    pub topic: String,
    /// Schema name, e.g. `sensor_msgs/msg/LaserScan` (empty without a schema).
    pub schema_name: String,
    /// Schema encoding, e.g. `ros2msg`.
    pub schema_encoding: String,
    /// Schema text (the concatenated `.msg` definition for `ros2msg`).
    pub schema_text: String,
    /// Message encoding, e.g. `cdr`.
    pub message_encoding: String,
    /// Number of messages on the channel.
    pub message_count: u64,
}

/// A message with its channel and log time, CDR bytes not yet decoded.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RawMcapMessage {
    /// Log time (ns).
    pub log_time: u64,
    /// Publish time (ns).
    pub publish_time: u64,
    /// Channel id (see [`McapReader::channel`]).
    pub channel_id: u16,
    /// CDR payload with its encapsulation header.
    pub data: Vec<u8>,
}

/// A decoded message of one of the types this crate defines.
#[derive(Debug, Clone, PartialEq)]
#[allow(missing_docs)]
// Each variant is named after, and holds, its message type.
// Records are handled one at a time, so the size of the largest variant (Odometry's two
// covariance matrices) costs nothing, while boxing it would allocate per message.
#[allow(clippy::large_enum_variant)]
pub enum Ros2Message {
    LaserScan(LaserScan),
    Odometry(Odometry),
    Image(Image),
    CompressedImage(CompressedImage),
    CameraInfo(CameraInfo),
    Twist(Twist),
    PoseStamped(PoseStamped),
    PoseWithCovarianceStamped(PoseWithCovarianceStamped),
    Path(PathMsg),
    String(StringMsg),
    Bool(BoolMsg),
    MarkerArray(MarkerArray),
    TFMessage(TFMessage),
}

/// A decoded message with its topic and log time.
#[derive(Debug, Clone, PartialEq)]
pub struct McapRecord {
    /// Log time.
    pub log_time: Timestamp,
    /// Topic.
    pub topic: String,
    /// The message.
    pub message: Ros2Message,
}

fn decode_known(schema: &str, data: &[u8]) -> Option<Result<Ros2Message, Ros2Error>> {
    fn d<T: RosMessage + DeserializeOwned>(
        data: &[u8],
        f: fn(T) -> Ros2Message,
    ) -> Result<Ros2Message, Ros2Error> {
        ros2::decode::<T>(data).map(f)
    }
    Some(match schema {
        LaserScan::TYPE_NAME => d(data, Ros2Message::LaserScan),
        Odometry::TYPE_NAME => d(data, Ros2Message::Odometry),
        Image::TYPE_NAME => d(data, Ros2Message::Image),
        CompressedImage::TYPE_NAME => d(data, Ros2Message::CompressedImage),
        CameraInfo::TYPE_NAME => d(data, Ros2Message::CameraInfo),
        Twist::TYPE_NAME => d(data, Ros2Message::Twist),
        PoseStamped::TYPE_NAME => d(data, Ros2Message::PoseStamped),
        PoseWithCovarianceStamped::TYPE_NAME => d(data, Ros2Message::PoseWithCovarianceStamped),
        PathMsg::TYPE_NAME => d(data, Ros2Message::Path),
        StringMsg::TYPE_NAME => d(data, Ros2Message::String),
        BoolMsg::TYPE_NAME => d(data, Ros2Message::Bool),
        MarkerArray::TYPE_NAME => d(data, Ros2Message::MarkerArray),
        TFMessage::TYPE_NAME => d(data, Ros2Message::TFMessage),
        _ => return None,
    })
}

/// Whether [`McapReader::messages`] can decode a schema name.
pub fn is_known_type(schema_name: &str) -> bool {
    decode_known(schema_name, &[]).is_some()
}

/// An MCAP file held in memory (MCAP readers need random access; recordings of a
/// footsteps run are tens of MB at most).
pub struct McapReader {
    path: PathBuf,
    channels: Vec<ChannelInfo>,
    messages: Vec<RawMcapMessage>,
}

impl std::fmt::Debug for McapReader {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("McapReader")
            .field("path", &self.path)
            .field("messages", &self.messages.len())
            .finish()
    }
}

impl McapReader {
    /// Reads and indexes a file: every record is parsed once, messages are kept in
    /// log-time order (stable: equal times keep file order).
    pub fn open(path: impl AsRef<Path>) -> Result<Self, McapLogError> {
        let path = path.as_ref().to_owned();
        let bytes = std::fs::read(&path).map_err(|source| McapLogError::Io {
            path: path.clone(),
            source,
        })?;
        Self::from_bytes(path, &bytes)
    }

    /// Reads an MCAP held in memory; `path` names it in errors.
    pub fn from_bytes(path: PathBuf, bytes: &[u8]) -> Result<Self, McapLogError> {
        super::framing::check(bytes).map_err(|reason| McapLogError::Format {
            path: path.clone(),
            reason,
        })?;
        let stream =
            mcap::MessageStream::new(bytes).map_err(|e| McapLogError::from_mcap(&path, e))?;
        let mut channels: BTreeMap<u16, ChannelInfo> = BTreeMap::new();
        let mut messages = Vec::new();
        for m in stream {
            let m = m.map_err(|e| McapLogError::from_mcap(&path, e))?;
            let c = &m.channel;
            let info = channels.entry(c.id).or_insert_with(|| ChannelInfo {
                id: c.id,
                topic: c.topic.clone(),
                schema_name: c
                    .schema
                    .as_ref()
                    .map(|s| s.name.clone())
                    .unwrap_or_default(),
                schema_encoding: c
                    .schema
                    .as_ref()
                    .map(|s| s.encoding.clone())
                    .unwrap_or_default(),
                schema_text: c
                    .schema
                    .as_ref()
                    .map(|s| String::from_utf8_lossy(&s.data).into_owned())
                    .unwrap_or_default(),
                message_encoding: c.message_encoding.clone(),
                message_count: 0,
            });
            info.message_count += 1;
            messages.push(RawMcapMessage {
                log_time: m.log_time,
                publish_time: m.publish_time,
                channel_id: c.id,
                data: m.data.into_owned(),
            });
        }
        messages.sort_by_key(|m| m.log_time);
        Ok(Self {
            path,
            channels: channels.into_values().collect(),
            messages,
        })
    }

    /// The file read.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Channels that carry at least one message, sorted by id.
    pub fn channels(&self) -> &[ChannelInfo] {
        &self.channels
    }

    /// The channel with this id.
    pub fn channel(&self, id: u16) -> Option<&ChannelInfo> {
        self.channels.iter().find(|c| c.id == id)
    }

    /// Topics, sorted, without duplicates.
    pub fn topics(&self) -> Vec<String> {
        let mut t: Vec<String> = self.channels.iter().map(|c| c.topic.clone()).collect();
        t.sort();
        t.dedup();
        t
    }

    /// All messages in log-time order, undecoded.
    pub fn raw_messages(&self) -> &[RawMcapMessage] {
        &self.messages
    }

    fn topic_channels(&self, topic: &str) -> Result<Vec<&ChannelInfo>, McapLogError> {
        let found: Vec<&ChannelInfo> = self.channels.iter().filter(|c| c.topic == topic).collect();
        if found.is_empty() {
            return Err(McapLogError::UnknownTopic {
                path: self.path.clone(),
                topic: topic.to_owned(),
                available: self.topics().join(", "),
            });
        }
        for c in &found {
            if c.message_encoding != "cdr" {
                return Err(McapLogError::Encoding {
                    path: self.path.clone(),
                    topic: topic.to_owned(),
                    encoding: c.message_encoding.clone(),
                });
            }
        }
        Ok(found)
    }

    fn decode_error(&self, topic: &str, log_time: u64, e: Ros2Error) -> McapLogError {
        McapLogError::Decode {
            path: self.path.clone(),
            topic: topic.to_owned(),
            log_time_ns: log_time,
            source: Box::new(e),
        }
    }

    /// Every message of `topic` decoded as `T`, in log-time order. The topic's schema
    /// must be `T`'s type.
    pub fn read<T: RosMessage + DeserializeOwned>(
        &self,
        topic: &str,
    ) -> Result<Vec<(Timestamp, T)>, McapLogError> {
        let channels = self.topic_channels(topic)?;
        for c in &channels {
            if c.schema_name != T::TYPE_NAME {
                return Err(McapLogError::WrongType {
                    path: self.path.clone(),
                    topic: topic.to_owned(),
                    expected: T::TYPE_NAME.to_owned(),
                    found: c.schema_name.clone(),
                });
            }
        }
        let ids: Vec<u16> = channels.iter().map(|c| c.id).collect();
        self.messages
            .iter()
            .filter(|m| ids.contains(&m.channel_id))
            .map(|m| {
                let msg = ros2::decode::<T>(&m.data)
                    .map_err(|e| self.decode_error(topic, m.log_time, e))?;
                Ok((
                    Timestamp::from_nanos(m.log_time.min(i64::MAX as u64) as i64),
                    msg,
                ))
            })
            .collect()
    }

    /// The messages of `topics` (all topics when empty) whose schema this crate
    /// defines, decoded lazily in log-time order. An asked-for topic that is missing,
    /// not CDR, or of a type this crate does not define is an error; when reading all
    /// topics, such channels are skipped.
    pub fn messages(&self, topics: &[&str]) -> Result<McapMessages<'_>, McapLogError> {
        let mut wanted = BTreeMap::new();
        if topics.is_empty() {
            for c in &self.channels {
                if c.message_encoding == "cdr" && is_known_type(&c.schema_name) {
                    wanted.insert(c.id, c);
                }
            }
        } else {
            for topic in topics {
                for c in self.topic_channels(topic)? {
                    if !is_known_type(&c.schema_name) {
                        return Err(McapLogError::WrongType {
                            path: self.path.clone(),
                            topic: c.topic.clone(),
                            expected: "a type footsteps-io defines".into(),
                            found: c.schema_name.clone(),
                        });
                    }
                    wanted.insert(c.id, c);
                }
            }
        }
        Ok(McapMessages {
            reader: self,
            wanted,
            next: 0,
        })
    }
}

/// Iterator over decoded messages (see [`McapReader::messages`]).
#[derive(Debug)]
pub struct McapMessages<'a> {
    reader: &'a McapReader,
    wanted: BTreeMap<u16, &'a ChannelInfo>,
    next: usize,
}

impl Iterator for McapMessages<'_> {
    type Item = Result<McapRecord, McapLogError>;

    fn next(&mut self) -> Option<Self::Item> {
        loop {
            let m = self.reader.messages.get(self.next)?;
            self.next += 1;
            let Some(c) = self.wanted.get(&m.channel_id) else {
                continue;
            };
            let decoded = decode_known(&c.schema_name, &m.data)?;
            return Some(
                decoded
                    .map(|message| McapRecord {
                        log_time: Timestamp::from_nanos(m.log_time.min(i64::MAX as u64) as i64),
                        topic: c.topic.clone(),
                        message,
                    })
                    .map_err(|e| self.reader.decode_error(&c.topic, m.log_time, e)),
            );
        }
    }
}
