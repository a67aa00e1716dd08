fn main() {
    let p = std::env::args().nth(1).unwrap();
    let sc = planner::Scenario::load(std::path::Path::new(&p)).unwrap_or_else(|e| panic!("{e}"));
    match planner::plan(&sc) {
        Ok(plan) => println!("{}", serde_json::to_string_pretty(&plan.summary).unwrap()),
        Err(e) => println!("error: {e}"),
    }
}
