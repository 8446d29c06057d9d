//! The one place where footsteps creates a DDS participant: on the loopback interface
//! unless the user names network interfaces explicitly.
//!
//! RustDDS advertises, joins multicast on and sends multicast from only the addresses
//! given to `with_only_networks`; with the patch in `vendor/rustdds` it also receives
//! only there when that is one IPv4 address (its unicast sockets are bound to it instead
//! of to every interface, and a loopback-only participant opens no multicast socket).
//! [`NetworkScope::Loopback`] names 127.0.0.1 alone: every locator announced is on the
//! host, discovery runs over RustDDS's same-host unicast announcements, and a packet from
//! another machine reaches no socket of ours. [`NetworkScope::Interfaces`] is the opt-in
//! for the paper's two computers (perception on one, navigation on the other): the
//! participant advertises and discovers on the named interfaces' IPv4 addresses.
//!
//! Every other module builds its ROS 2 context through [`dds_context`], so there is no
//! second code path that could forget the restriction.

use ros2_client::dds::rustdds::{DomainParticipant, DomainParticipantBuilder};
use ros2_client::{Context, NodeName, NodeOptions};
use std::net::{IpAddr, Ipv4Addr};

use crate::NodeError;

/// The address of the default, loopback-only scope.
pub const LOOPBACK: IpAddr = IpAddr::V4(Ipv4Addr::LOCALHOST);

/// The largest DDS domain id: the RTPS port mapping (7400 + 250·domain) leaves the
/// 16-bit port range above 232.
pub const MAX_DOMAIN_ID: u16 = 232;

/// Which networks a participant uses.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum NetworkScope {
    /// 127.0.0.1 only (the default): nothing leaves the host, nothing from outside is read.
    #[default]
    Loopback,
    /// The IPv4 addresses of the named interfaces (`--network-interface IFACE`).
    Interfaces(Vec<NamedAddress>),
}

/// An interface and the IPv4 address footsteps uses on it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NamedAddress {
    /// The interface name (`eth0`, `veth1`, …).
    pub interface: String,
    /// Its IPv4 address.
    pub address: Ipv4Addr,
}

impl NetworkScope {
    /// The scope of the interfaces `names`, each resolved to its IPv4 address; an empty
    /// list is [`NetworkScope::Loopback`]. A name that is no interface, or one without an
    /// IPv4 address, is an error listing the interfaces there are.
    pub fn from_interface_names(names: &[String]) -> Result<Self, NodeError> {
        if names.is_empty() {
            return Ok(Self::Loopback);
        }
        let available = interface_addresses()?;
        let mut out: Vec<NamedAddress> = Vec::new();
        for name in names {
            let found = available
                .iter()
                .find(|(interface, _)| interface == name)
                .map(|(_, address)| *address);
            match found {
                Some(address) => {
                    if !out.iter().any(|a| a.address == address) {
                        out.push(NamedAddress {
                            interface: name.clone(),
                            address,
                        });
                    }
                }
                None => {
                    let mut names: Vec<String> = available
                        .iter()
                        .map(|(n, a)| format!("{n} ({a})"))
                        .collect();
                    names.dedup();
                    return Err(NodeError::Network(format!(
                        "--network-interface {name}: no such interface with an IPv4 address; \
                         this host has {}",
                        if names.is_empty() {
                            "none".to_string()
                        } else {
                            names.join(", ")
                        }
                    )));
                }
            }
        }
        Ok(Self::Interfaces(out))
    }

    /// The addresses the participant is limited to.
    pub fn addresses(&self) -> Vec<IpAddr> {
        match self {
            Self::Loopback => vec![LOOPBACK],
            Self::Interfaces(named) => named.iter().map(|n| IpAddr::V4(n.address)).collect(),
        }
    }

    /// Whether this is the loopback-only default.
    pub fn is_loopback(&self) -> bool {
        self.addresses().iter().all(IpAddr::is_loopback)
    }

    /// How the start-up line names the scope.
    pub fn describe(&self) -> String {
        match self {
            Self::Loopback => "loopback only (127.0.0.1)".to_string(),
            Self::Interfaces(named) => named
                .iter()
                .map(|n| format!("{} ({})", n.interface, n.address))
                .collect::<Vec<_>>()
                .join(", "),
        }
    }
}

/// Every interface of the host with an IPv4 address, in the order the system lists them.
fn interface_addresses() -> Result<Vec<(String, Ipv4Addr)>, NodeError> {
    let addrs = nix::ifaddrs::getifaddrs()
        .map_err(|e| NodeError::Network(format!("listing the network interfaces: {e}")))?;
    Ok(addrs
        .filter_map(|ifa| {
            let address = ifa.address?.as_sockaddr_in()?.ip();
            Some((ifa.interface_name, address))
        })
        .collect())
}

/// Bounds the memory DDS may spend reassembling one fragmented sample (bytes), for every
/// participant of this process: fragments of larger samples are dropped, and each reader
/// keeps at most twice this in incomplete samples (the patched RustDDS's bound).
pub fn bound_fragmented_samples(max_sample_bytes: usize) {
    ros2_client::dds::rustdds::set_max_fragmented_sample_size(max_sample_bytes);
}

/// DATA_FRAG submessages dropped so far because their sample exceeded the bound.
pub fn refused_fragmented_samples() -> u64 {
    ros2_client::dds::rustdds::refused_fragmented_samples()
}

/// A DDS participant on `domain_id` limited to `scope`.
pub fn dds_participant(
    domain_id: u16,
    scope: &NetworkScope,
) -> Result<DomainParticipant, NodeError> {
    if domain_id > MAX_DOMAIN_ID {
        return Err(NodeError::DomainId(domain_id));
    }
    DomainParticipantBuilder::new(domain_id)
        .with_only_networks(scope.addresses())
        .same_host_loopback(true)
        .build()
        .map_err(|e| NodeError::Dds(format!("participant on domain {domain_id}: {e}")))
}

/// A ROS 2 context over a [`dds_participant`].
pub fn dds_context(domain_id: u16, scope: &NetworkScope) -> Result<Context, NodeError> {
    let participant = dds_participant(domain_id, scope)?;
    Context::from_domain_participant(participant)
        .map_err(|e| NodeError::Dds(format!("ROS 2 context on domain {domain_id}: {e}")))
}

/// A ROS 2 node `namespace`/`name` on a [`dds_context`], without rosout logging or
/// parameter services (its parameters come from the command line and files), with its
/// context.
///
/// Keep the context and drop it after the node: `ros2_client::Node` drops its own context
/// before its parameter-events writer, so were the node's context the last one, the DDS
/// event loop would stop first and RustDDS would log an ERROR for that writer on every
/// clean shutdown.
pub fn dds_node(
    domain_id: u16,
    scope: &NetworkScope,
    namespace: &str,
    name: &str,
) -> Result<(ros2_client::Node, Context), NodeError> {
    let context = dds_context(domain_id, scope)?;
    let node_name = NodeName::new(namespace, name)
        .map_err(|e| NodeError::Name(format!("node name {namespace:?}/{name:?}: {e:?}")))?;
    let options = NodeOptions::new()
        .enable_rosout(false)
        .start_parameter_services(false);
    let node = context
        .new_node(node_name, options)
        .map_err(|e| NodeError::Dds(format!("node {name}: {e:?}")))?;
    Ok((node, context))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::{Path, PathBuf};

    fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return;
        };
        for entry in entries.flatten() {
            let path = entry.path();
            if path.is_dir() && !path.ends_with("target") {
                rust_files(&path, out);
            } else if path.extension().is_some_and(|e| e == "rs") {
                out.push(path);
            }
        }
    }

    /// The invariant of this module: no other source file in the workspace builds a DDS
    /// participant or a ROS 2 context its own way.
    #[test]
    fn this_is_the_only_place_that_creates_a_participant() {
        let crates = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let mut files = Vec::new();
        rust_files(&crates, &mut files);
        assert!(files.len() > 20, "found only {} sources", files.len());
        let forbidden = [
            "DomainParticipantBuilder",
            "DomainParticipant::new",
            "Context::new(",
            "Context::with_options",
            "Context::from_domain_participant",
        ];
        let mut offenders = Vec::new();
        for file in files
            .iter()
            .filter(|f| !f.ends_with("footsteps-ros/src/participant.rs"))
        {
            let text = std::fs::read_to_string(file).unwrap_or_default();
            for pattern in forbidden {
                // A whole-word match: `RenderContext::new(` is somebody else's type.
                let hit = text.match_indices(pattern).any(|(i, _)| {
                    !text[..i]
                        .chars()
                        .next_back()
                        .is_some_and(|c| c.is_alphanumeric() || c == '_')
                });
                if hit {
                    offenders.push(format!("{} uses {pattern}", file.display()));
                }
            }
        }
        assert!(offenders.is_empty(), "{offenders:#?}");
    }

    #[test]
    fn domain_ids_beyond_the_port_mapping_are_refused() {
        assert!(matches!(
            dds_participant(MAX_DOMAIN_ID + 1, &NetworkScope::Loopback),
            Err(NodeError::DomainId(233))
        ));
        assert_eq!(NetworkScope::Loopback.addresses(), vec![LOOPBACK]);
        assert!(NetworkScope::Loopback.is_loopback());
    }

    #[test]
    fn loopback_resolves_by_name_and_unknown_interfaces_are_named() {
        let lo = NetworkScope::from_interface_names(&["lo".to_string()]).expect("lo");
        assert_eq!(lo.addresses(), vec![LOOPBACK]);
        assert!(lo.is_loopback());
        let err = NetworkScope::from_interface_names(&["no-such-if0".to_string()])
            .expect_err("unknown interface")
            .to_string();
        assert!(
            err.contains("no-such-if0") && err.contains("lo (127.0.0.1)"),
            "{err}"
        );
        assert_eq!(
            NetworkScope::from_interface_names(&[]).expect("empty"),
            NetworkScope::Loopback
        );
    }
}
