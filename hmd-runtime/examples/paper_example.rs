//! The paper's example end to end: Algorithm 1 on Fig. 1's input, printing Fig. 2 and
//! Table 1. Run with `cargo run -p hmd-runtime --example paper_example`.

#[path = "../tests/common_paper.rs"]
mod common_paper;

fn main() {
    let p = common_paper::paper();
    let sol = p.chain.inverse(&p.target);
    for (b, name) in ["PRIMARY", "SECONDARY"].iter().enumerate() {
        let br = &sol.branches[b];
        println!("-----{name} SOLUTION -----");
        for (j, h) in br.joints.iter().enumerate() {
            println!("alpha{}_hat_ = {h}", j + 1);
        }
        println!(
            "status {}, forward-kinematics residual {:.1e}",
            br.status, br.fk_residual
        );
    }
    println!("\nTable 1 (time derivatives)");
    println!("sol joint  alpha      alpha'     alpha''    alpha'''   d          d'         d''        d'''");
    for (b, br) in sol.branches.iter().enumerate() {
        for (j, h) in br.joints.iter().enumerate() {
            let (a, d) = h.derivatives();
            let row: Vec<String> = a
                .iter()
                .chain(d.iter())
                .map(|x| format!("{x:<10.4}"))
                .collect();
            println!("{:<3} {:<5}  {}", b + 1, j + 1, row.join(" "));
        }
    }
}
