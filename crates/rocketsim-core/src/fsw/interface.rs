//! The messages a vehicle's flight software exchanges, by name and field, in their declared
//! units: its interface.
//!
//! Each port is one message. Where the vehicle's buses declare it (its interface control
//! document: an IMU's increments, a servo controller's commands and measured angles, the 458
//! frame to the boosters) the port is that ICD message, its fields the ICD's in the ICD's
//! units, and it crosses as the ICD's 16-bit words. What no bus carries is an *implied*
//! port, its fields in SI with the unit in the name, crossing as numbers:
//!
//! | port | direction | fields |
//! |---|---|---|
//! | `<imu>_increments` | to the flight software | `dv_x` … `dv_z` (m/s), `dtheta_x` … `dtheta_z` (rad), of an IMU on no bus |
//! | `gimbal_measured` | to | `<engine>_dy`, `<engine>_dz` (rad): the servos no bus reads back |
//! | `sequence` | to | one per event of the run (s): the time it fired, for the events fired since the last cycle |
//! | `gimbal_commands` | from the flight software | `<engine>_dy`, `<engine>_dz` (rad): the engines no bus carries |
//! | `rcs_command` | from | `x_n_m`, `y_n_m`, `z_n_m`: the reaction-control torque, body axes (with `[computer.rcs]`) |
//! | `sequence_command` | from | one per event (s): fire that event at that time (at once if it is not later than now) |

use crate::model::Vehicle;
use crate::model::network::{MessageRef, Role};

/// Which way a port's message goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// From the vehicle to the flight software.
    ToSoftware,
    /// From the flight software to the vehicle.
    FromSoftware,
}

/// What a port carries, for the simulation to route it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum PortKind {
    /// IMU `k`'s increments since its last message (Δv in body axes then Δθ).
    ImuIncrements(usize),
    /// The measured swing angles (δy, δz) of these engines.
    ServoMeasured(Vec<usize>),
    /// The events fired since the last cycle.
    Sequence,
    /// Swing-angle commands (δy, δz) for these engines, on a servo controller's bus message.
    ServoCommands(Vec<usize>),
    /// The 458 frame: the height, then swing-angle commands for these engines.
    BoosterCommands(Vec<usize>),
    /// Swing-angle commands for engines no bus carries.
    GimbalCommands(Vec<usize>),
    /// The reaction-control torque, body axes.
    Rcs,
    /// Events to fire, each at a time.
    SequenceCommand,
}

/// One field of a port.
#[derive(Debug, Clone, PartialEq)]
pub struct Field {
    /// Its name in the port.
    pub name: String,
    /// Its unit as declared (`m/s`, `rad`, `deg`, ...).
    pub unit: String,
    /// The size of one `unit` in SI.
    pub unit_si: f64,
    /// Which value of the payload it is: for an ICD message, its slot (an IMU's Δv x, y, z,
    /// Δθ x, y, z; a servo message's δy, δz per engine; the 458 frame's height first); for an
    /// implied port, its place.
    pub slot: usize,
}

/// One message of the interface.
#[derive(Debug, Clone, PartialEq)]
pub struct Port {
    /// Its name: the ICD message's, or the implied port's.
    pub name: String,
    /// Which way it goes.
    pub direction: Direction,
    /// What it carries.
    pub kind: PortKind,
    /// Its fields, in the ICD's order (an implied port: in the order of the table above).
    pub fields: Vec<Field>,
    /// The declared ICD message it is, which crosses as 16-bit words; `None` for an implied
    /// port, which crosses as numbers.
    pub message: Option<MessageRef>,
}

/// The flight software's messages for one vehicle.
#[derive(Debug, Clone, PartialEq)]
pub struct Interface {
    /// Every port, those to the flight software first.
    pub ports: Vec<Port>,
    /// The events of the run, in the engine's order (the `sequence` ports' fields).
    pub events: Vec<String>,
}

/// The implied port names, which a declared message may not take.
pub const IMPLIED_PORTS: [&str; 5] = [
    "gimbal_measured",
    "sequence",
    "gimbal_commands",
    "rcs_command",
    "sequence_command",
];

impl Interface {
    /// The interface of `v`'s flight software.
    pub fn of(v: &Vehicle) -> Interface {
        let decl = v.network.as_ref();
        let mil = decl.and_then(|d| d.mil1553.as_ref());
        let link = decl.and_then(|d| d.link458.as_ref());
        let events: Vec<String> = v.events_flown().into_iter().map(|e| e.name).collect();
        let mut ports = Vec::new();
        let declared = |i: usize, direction: Direction, kind: PortKind| {
            let m = &mil.expect("a declared port has its bus").messages[i];
            Port {
                name: m.name.clone(),
                direction,
                kind,
                fields: m.fields.iter().map(field_of).collect(),
                message: Some(MessageRef::Mil1553(i)),
            }
        };
        let terminal_message = |role: &Role, kind: crate::bus::icd::PayloadKind| {
            let m = mil?;
            let t = m.terminals.iter().position(|t| t.role == *role)?;
            m.messages
                .iter()
                .position(|msg| msg.terminal == t && msg.kind == kind)
        };
        use crate::bus::icd::PayloadKind as K;
        for (k, imu) in v.imus.iter().enumerate() {
            match terminal_message(&Role::Imu(k), K::ImuIncrements) {
                Some(i) => ports.push(declared(
                    i,
                    Direction::ToSoftware,
                    PortKind::ImuIncrements(k),
                )),
                None => ports.push(implied(
                    &format!("{}_increments", imu.name),
                    Direction::ToSoftware,
                    PortKind::ImuIncrements(k),
                    [
                        ("dv_x", "m/s"),
                        ("dv_y", "m/s"),
                        ("dv_z", "m/s"),
                        ("dtheta_x", "rad"),
                        ("dtheta_y", "rad"),
                        ("dtheta_z", "rad"),
                    ]
                    .iter()
                    .map(|(n, u)| (n.to_string(), u.to_string())),
                )),
            }
        }
        // The servo controllers' terminals, and the engines each bus carries.
        let servo_terminals: Vec<(usize, &Vec<usize>)> = mil
            .map(|m| {
                m.terminals
                    .iter()
                    .enumerate()
                    .filter_map(|(i, t)| match &t.role {
                        Role::Servo(e) => Some((i, e)),
                        _ => None,
                    })
                    .collect()
            })
            .unwrap_or_default();
        let mut read_back = vec![false; v.engines.len()];
        let mut carried = vec![false; v.engines.len()];
        for &(ti, engines) in &servo_terminals {
            let m = mil.expect("servo terminals are on a bus");
            for &e in engines {
                carried[e] = true;
            }
            if let Some(i) = m
                .messages
                .iter()
                .position(|msg| msg.terminal == ti && msg.kind == K::ServoMeasured)
            {
                for &e in engines {
                    read_back[e] = true;
                }
                ports.push(declared(
                    i,
                    Direction::ToSoftware,
                    PortKind::ServoMeasured(engines.clone()),
                ));
            }
        }
        if let Some(l) = link {
            for &e in &l.engines {
                carried[e] = true;
            }
        }
        let unread: Vec<usize> = (0..v.engines.len())
            .filter(|&e| v.engines[e].servo.is_some() && !read_back[e])
            .collect();
        if !unread.is_empty() {
            ports.push(implied(
                "gimbal_measured",
                Direction::ToSoftware,
                PortKind::ServoMeasured(unread.clone()),
                angle_fields(v, &unread),
            ));
        }
        ports.push(implied(
            "sequence",
            Direction::ToSoftware,
            PortKind::Sequence,
            events.iter().map(|e| (e.clone(), "s".to_string())),
        ));
        for &(ti, engines) in &servo_terminals {
            let m = mil.expect("servo terminals are on a bus");
            if let Some(i) = m
                .messages
                .iter()
                .position(|msg| msg.terminal == ti && msg.kind == K::ServoCommands)
            {
                ports.push(declared(
                    i,
                    Direction::FromSoftware,
                    PortKind::ServoCommands(engines.clone()),
                ));
            }
        }
        if let Some(l) = link {
            ports.push(Port {
                name: l.message.name.clone(),
                direction: Direction::FromSoftware,
                kind: PortKind::BoosterCommands(l.engines.clone()),
                fields: l.message.fields.iter().map(field_of).collect(),
                message: Some(MessageRef::Link458),
            });
        }
        let direct: Vec<usize> = (0..v.engines.len()).filter(|&e| !carried[e]).collect();
        if !direct.is_empty() {
            ports.push(implied(
                "gimbal_commands",
                Direction::FromSoftware,
                PortKind::GimbalCommands(direct.clone()),
                angle_fields(v, &direct),
            ));
        }
        if v.computer.as_ref().is_some_and(|c| c.rcs.is_some()) {
            ports.push(implied(
                "rcs_command",
                Direction::FromSoftware,
                PortKind::Rcs,
                ["x_n_m", "y_n_m", "z_n_m"]
                    .iter()
                    .map(|n| (n.to_string(), "N.m".to_string())),
            ));
        }
        ports.push(implied(
            "sequence_command",
            Direction::FromSoftware,
            PortKind::SequenceCommand,
            events.iter().map(|e| (e.clone(), "s".to_string())),
        ));
        Interface { ports, events }
    }

    /// The port named `name`.
    pub fn port(&self, name: &str) -> Option<usize> {
        self.ports.iter().position(|p| p.name == name)
    }

    /// The first port of `kind`.
    pub fn port_of(&self, kind: &PortKind) -> Option<usize> {
        self.ports.iter().position(|p| p.kind == *kind)
    }

    /// The ports going `direction`, by index.
    pub fn ports_going(&self, direction: Direction) -> impl Iterator<Item = (usize, &Port)> {
        self.ports
            .iter()
            .enumerate()
            .filter(move |(_, p)| p.direction == direction)
    }

    /// The interface as text: a line per port (its number on the wire, name, direction, and
    /// how it crosses: the ICD message's word count, or numbers), then a line per field (its
    /// unit and, for an ICD message, its word, shift, width, LSB and signedness). It is what
    /// both ends of a socket must agree on, and its FNV-1a hash is the handshake's
    /// ([`Interface::fingerprint`]); the README's "Your own flight software" gives its form.
    pub fn describe(&self, v: &Vehicle) -> String {
        let mut out = String::from("rocketsim flight software interface 1\n");
        for (i, p) in self.ports.iter().enumerate() {
            let dir = match p.direction {
                Direction::ToSoftware => "to",
                Direction::FromSoftware => "from",
            };
            let decl = p
                .message
                .and_then(|m| v.network.as_ref().and_then(|n| n.message(m)));
            let coding = match decl {
                Some(d) => format!("words {}", d.words),
                None => "numbers".to_string(),
            };
            out.push_str(&format!(
                "port {i} {} {dir} {coding} fields {}\n",
                p.name,
                p.fields.len()
            ));
            for (k, f) in p.fields.iter().enumerate() {
                out.push_str(&format!("  field {k} {} {}", f.name, f.unit));
                if let Some(fd) = decl.and_then(|d| d.fields.get(k)) {
                    out.push_str(&format!(
                        " word {} shift {} bits {} lsb {:e} signed {}",
                        fd.word, fd.shift, fd.scale.bits, fd.scale.lsb, fd.scale.signed
                    ));
                }
                out.push('\n');
            }
        }
        out
    }

    /// A 64-bit fingerprint of [`Interface::describe`] (FNV-1a): two ends with the same
    /// fingerprint encode and decode every message alike.
    pub fn fingerprint(&self, v: &Vehicle) -> u64 {
        fnv1a(self.describe(v).as_bytes())
    }
}

/// FNV-1a, 64 bits.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

fn field_of(f: &crate::bus::icd::FieldDecl) -> Field {
    Field {
        name: f.name.clone(),
        unit: f.unit.clone(),
        unit_si: f.unit_si,
        slot: f.slot,
    }
}

fn implied(
    name: &str,
    direction: Direction,
    kind: PortKind,
    fields: impl Iterator<Item = (String, String)>,
) -> Port {
    Port {
        name: name.to_string(),
        direction,
        kind,
        fields: fields
            .enumerate()
            .map(|(slot, (name, unit))| Field {
                name,
                unit,
                unit_si: 1.0,
                slot,
            })
            .collect(),
        message: None,
    }
}

fn angle_fields(v: &Vehicle, engines: &[usize]) -> impl Iterator<Item = (String, String)> + use<> {
    let names: Vec<String> = engines.iter().map(|&e| v.engines[e].name.clone()).collect();
    names.into_iter().flat_map(|n| {
        [
            (format!("{n}_dy"), "rad".to_string()),
            (format!("{n}_dz"), "rad".to_string()),
        ]
    })
}

/// One cycle's messages: per port its fields' values in their declared units, its words
/// (a port that crosses as ICD words), and whether it is there.
#[derive(Debug, Clone, PartialEq)]
pub struct Messages {
    /// Per port, per field, in the field's declared unit (NaN where a field has no value).
    pub values: Vec<Vec<f64>>,
    /// Per port, the data words (ports that are ICD messages); empty otherwise.
    pub words: Vec<Vec<u16>>,
    /// Per port, whether the message is there this cycle.
    pub present: Vec<bool>,
}

impl Messages {
    /// No message yet, with a buffer for each port of `interface`.
    pub fn new(interface: &Interface) -> Messages {
        Messages {
            values: interface
                .ports
                .iter()
                .map(|p| vec![f64::NAN; p.fields.len()])
                .collect(),
            words: vec![Vec::new(); interface.ports.len()],
            present: vec![false; interface.ports.len()],
        }
    }

    /// Every port absent (buffers kept).
    pub fn clear(&mut self) {
        for (k, p) in self.present.iter_mut().enumerate() {
            if *p {
                self.values[k].iter_mut().for_each(|x| *x = f64::NAN);
                self.words[k].clear();
            }
            *p = false;
        }
    }

    /// Port `port`'s values, if it is there.
    pub fn get(&self, port: usize) -> Option<&[f64]> {
        self.present
            .get(port)
            .copied()
            .unwrap_or(false)
            .then(|| self.values[port].as_slice())
    }

    /// Marks port `port` there and gives its values to fill (they start as they were left).
    pub fn set(&mut self, port: usize) -> &mut Vec<f64> {
        self.present[port] = true;
        &mut self.values[port]
    }
}
