//! The program's constant tables: counts, state ids, priorities and ceilings as the analysis
//! computed them, lock protocols, restore times, `preserves`; and the trace event types.

use super::*;

impl Gen<'_> {
    /// The tables, in the order the emitted crate lists them.
    pub(super) fn tables(&self, w: &mut Writer) {
        let m = self.m;
        let n_dev = m.platform.devices.len();
        w.line("// ---------------------------------------------------------------------------------------------");
        w.line("// Tables: priorities and ceilings (as the analysis computed them), lock protocols, preserves.");
        w.line("// ---------------------------------------------------------------------------------------------");
        w.blank();
        w.line("/// Lock protocol of each resource.");
        w.line("#[derive(Clone, Copy, Debug, PartialEq, Eq)]");
        w.line("pub enum Protocol {\n    None,\n    Inherit,\n    Ceiling,\n}");
        w.blank();
        let nb: Vec<String> = m
            .states
            .iter()
            .map(|s| s.behaviors.len().to_string())
            .collect();
        w.line("/// Behaviors per state.");
        w.line(format!(
            "pub const N_BEHAVIORS: [usize; N_STATES] = [{}];",
            nb.join(", ")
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
        w.open("pub const PRESERVES: [[&[Device]; MAX_BEHAVIORS]; N_STATES] = [");
        for s in &m.states {
            let mut p: Vec<String> = s
                .behaviors
                .iter()
                .map(|b| format!("&{}", self.devices_list(&b.preserves)))
                .collect();
            p.resize(self.max_behaviors, "&[]".into());
            w.line(format!("[{}], // {}", p.join(", "), s.name));
        }
        w.close("];");
        w.blank();
    }

    pub(super) fn events(&self, w: &mut Writer) {
        w.raw(EVENTS);
    }
}
