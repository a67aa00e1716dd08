mod common;
use planner::replan::{Base, Changes, From};
#[test]
fn scratch() {
    for (name, t) in [("wall-v2.yaml", 1.1278175468941853), ("stress.yaml", 17.63075458787088)] {
        let plan = planner::plan(&common::scenario(name, &[])).unwrap();
        let base = Base::new(&plan).unwrap();
        let k = plan.samples.partition_point(|p| p.t <= t) - 1;
        let (a, b) = (&plan.samples[k], &plan.samples[k + 1]);
        eprintln!("{name} k {k} a.t {} b.t {} a.sd {} b.sd {} a.sdd {} a.s {} b.s {}", a.t, b.t, a.sd, b.sd, a.sdd, a.s, b.s);
        let r = base.replan(From::At(t), &Changes::default());
        match r {
            Ok(o) => { let p = &o.replanned().plan; eprintln!("{:?}", &p.samples[..2].iter().map(|s| (s.t, s.s, s.sd, s.sdd)).collect::<Vec<_>>()); }
            Err(e) => eprintln!("{e}"),
        }
    }
}
