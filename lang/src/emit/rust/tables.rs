//! The program's constant tables: counts, state ids, priorities and ceilings as the analysis
//! computed them, lock protocols, restore times, `preserves`; and the trace event types.

use super::*;

impl Gen<'_> {
    /// The tables, in the order the emitted crate lists them.
    pub(super) fn tables(&self, w: &mut Writer) {
        let m = self.m;
        let n_dev = m.platform.devices.len();
        let n_states = m.states.len().max(1);
        w.line("// ---------------------------------------------------------------------------------------------");
        w.line("// Tables: priorities and ceilings (as the analysis computed them), lock protocols, preserves.");
        w.line("// ---------------------------------------------------------------------------------------------");
        w.blank();
        w.line(format!("pub const N_STATES: usize = {n_states};"));
        w.line(format!("/// The most behaviors any state has (the size of the behavior table).\npub const MAX_BEHAVIORS: usize = {};", self.max_behaviors));
        w.line(format!("pub const N_DEVICES: usize = {n_dev};"));
        w.line(format!(
            "/// The most arguments any actuator takes.\npub const MAX_ARGS: usize = {};",
            self.max_args
        ));
        w.line(format!(
            "/// 32-bit words a kept `for` argument takes (3 for a `pos` or `pose`, else 1).\npub const ARG_WORDS: usize = {};",
            self.arg_words
        ));
        w.line(
            "/// No behavior, no resource, no pending state change.\npub const NONE: u8 = u8::MAX;",
        );
        w.blank();
        w.line("/// Lock protocol of each resource.");
        w.line("#[derive(Clone, Copy, Debug, PartialEq, Eq)]");
        w.line("pub enum Protocol {\n    None,\n    Inherit,\n    Ceiling,\n}");
        w.blank();
        for (i, s) in m.states.iter().enumerate() {
            w.line(format!("/// state `{}`", s.name));
            w.line(format!(
                "pub const {}: u8 = {i};",
                snake(&s.name).to_ascii_uppercase()
            ));
        }
        w.blank();
        let nb: Vec<String> = m
            .states
            .iter()
            .map(|s| s.behaviors.len().to_string())
            .collect();
        w.line("/// Behaviors per state.");
        w.line(format!(
            "pub const N_BEHAVIORS: [usize; N_STATES] = [{}];",
            if nb.is_empty() {
                "0".into()
            } else {
                nb.join(", ")
            }
        ));
        w.line("/// Base priority of each behavior, per state, by index in source order.");
        if let Some(a) = self.analysis {
            w.line("///");
            w.line(
                "/// As `mindartc check` proved them (effective priority, worst-case blocking B):",
            );
            for (st, facts) in m.states.iter().zip(&a.states) {
                for bf in &facts.behaviors {
                    w.line(format!(
                        "/// - `{}.{}`: priority {}, effective {}, B = {}",
                        st.name, bf.name, bf.base_priority, bf.effective_priority, bf.blocking
                    ));
                }
            }
        }
        w.open("pub const PRIORITY: [[u32; MAX_BEHAVIORS]; N_STATES] = [");
        for s in &m.states {
            let mut p: Vec<String> = s.behaviors.iter().map(|b| b.priority.to_string()).collect();
            p.resize(self.max_behaviors, "0".into());
            w.line(format!("[{}], // {}", p.join(", "), s.name));
        }
        if m.states.is_empty() {
            w.line(format!("[0; {}],", self.max_behaviors));
        }
        w.close("];");
        w.line("/// ceiling(R) per state: the highest priority of a behavior of the state that locks R.");
        w.open("pub const CEILING: [[Option<u32>; N_DEVICES]; N_STATES] = [");
        for s in &m.states {
            let c: Vec<String> = (0..n_dev)
                .map(|d| match s.ceilings.get(d).copied().flatten() {
                    Some(c) => format!("Some({c})"),
                    None => "None".into(),
                })
                .collect();
            w.line(format!("[{}], // {}", c.join(", "), s.name));
        }
        if m.states.is_empty() {
            w.line("[None; N_DEVICES],");
        }
        w.close("];");
        let protos: Vec<String> = (0..n_dev)
            .map(|d| {
                let p = m
                    .resources
                    .iter()
                    .find(|r| r.device == d)
                    .map(|r| r.protocol)
                    .unwrap_or(Protocol::None);
                match p {
                    Protocol::None => "Protocol::None",
                    Protocol::Inherit => "Protocol::Inherit",
                    Protocol::Ceiling => "Protocol::Ceiling",
                }
                .to_string()
            })
            .collect();
        let devs: Vec<String> = m.platform.devices.iter().map(|d| d.name.clone()).collect();
        w.line(format!("/// Protocol per device ({}).", devs.join(", ")));
        w.line(format!(
            "pub const PROTOCOL: [Protocol; N_DEVICES] = [{}];",
            protos.join(", ")
        ));
        let restore: Vec<String> = m
            .platform
            .devices
            .iter()
            .map(|d| d.restore_ms.to_string())
            .collect();
        w.line("/// Time to restore each device on resume (`preserves`), in ms.");
        w.line(format!(
            "pub const RESTORE_MS: [u32; N_DEVICES] = [{}];",
            restore.join(", ")
        ));
        w.line("/// The devices each behavior `preserves`, in list order.");
        w.open("pub const PRESERVES: [[&[u8]; MAX_BEHAVIORS]; N_STATES] = [");
        for s in &m.states {
            let mut p: Vec<String> = s
                .behaviors
                .iter()
                .map(|b| {
                    let d: Vec<String> = b.preserves.iter().map(|d| d.to_string()).collect();
                    format!("&[{}]", d.join(", "))
                })
                .collect();
            p.resize(self.max_behaviors, "&[]".into());
            w.line(format!("[{}], // {}", p.join(", "), s.name));
        }
        if m.states.is_empty() {
            w.line(format!("[&[]; {}],", self.max_behaviors));
        }
        w.close("];");
        w.blank();
    }

    pub(super) fn events(&self, w: &mut Writer) {
        w.raw(EVENTS);
    }
}
