// End-to-end tests of the flexlink executable: modal table, simulations, eval, bad input.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_support.hpp"
#include "flexlink/flexlink.hpp"
#include "flexlink/io/arm_file.hpp"
#include "flexlink/simulate/cvode.hpp"
#include "support.hpp"

namespace fs = std::filesystem;
using flexlink::test::relativeError;

namespace {

struct Run {
  int status;
  std::string out, err;
};

using flexlink::test::slurp;
const fs::path& scratch() { return flexlink::test::scratchDirectory("flexlink_cli_test_"); }

Run run(const std::string& arguments) {
  const fs::path out = scratch() / "stdout.txt", err = scratch() / "stderr.txt";
  const std::string command = std::string("'") + FLEXLINK_CLI + "' " + arguments + " > '" +
                              out.string() + "' 2> '" + err.string() + "'";
  const int raw = std::system(command.c_str());
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, slurp(out), slurp(err)};
}

const std::string kPaper = std::string(FLEXLINK_EXAMPLES) + "/de_luca_siciliano_1991.yaml";

std::vector<std::vector<double>> readCsv(const fs::path& p, std::string& header) {
  std::ifstream in(p);
  std::getline(in, header);
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream s(line);
    std::string cell;
    while (std::getline(s, cell, ',')) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}

// Writes a YAML file with `text`, runs `arguments` on it with -o to a pre-existing file,
// and checks exit code 2, the message, and that the output file is untouched.
void expectBadInput(const std::string& name, const std::string& text, const std::string& command,
                    const std::vector<std::string>& mustContain, const std::string& extra = "") {
  const fs::path yaml = scratch() / (name + ".yaml");
  std::ofstream(yaml) << text;
  const fs::path output = scratch() / (name + ".csv");
  std::ofstream(output) << "previous contents\n";
  const std::string outOption = command == "simulate" ? " -o '" + output.string() + "'" : "";
  const Run r = run(command + " '" + yaml.string() + "'" + outOption + " " + extra);
  INFO(name << ": " << r.err);
  CHECK(r.status == 2);
  for (const auto& s : mustContain) CHECK(r.err.find(s) != std::string::npos);
  CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);  // one message
  CHECK(slurp(output) == "previous contents\n");
  for (const auto& entry : fs::directory_iterator(scratch())) {
    CHECK(entry.path().string().find(".tmp") == std::string::npos);  // no temporary left
  }
}

std::string paperArmWith(const std::string& replaceFrom, const std::string& replaceTo) {
  std::string text = slurp(kPaper);
  const auto at = text.find(replaceFrom);
  REQUIRE(at != std::string::npos);
  return text.replace(at, replaceFrom.size(), replaceTo);
}

}  // namespace

TEST_CASE("flexlink modes --format json reproduces the paper's table", "[cli][paper]") {
  const Run r = run("modes '" + kPaper + "' --format json");
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);
  auto mode = [&](int link, int m) { return j["links"][link]["modes"][m]; };
  auto printed = [](double v, double t, double d) { return std::abs(v - t) <= 0.5 * d + 1e-12; };
  const double f[] = {0.48, 1.80, 2.18, 15.91}, phi[] = {0.186, 0.215, 0.883, -0.069},
               dphi[] = {0.657, -0.560, 2.641, -10.853}, v[] = {0.007, 0.013, 0.033, 0.054},
               w[] = {0.002, 0.004, 0.012, 0.016};
  for (int i = 0; i < 4; ++i) {
    const auto m = mode(i / 2, i % 2);
    CHECK(printed(m["frequency_hz"], f[i], 0.01));
    CHECK(printed(m["phi_tip"], phi[i], 1e-3));
    CHECK(printed(m["dphi_tip"], dphi[i], 1e-3));
    CHECK(printed(m["v"], v[i], 1e-3));
    CHECK(printed(m["w"], w[i], 1e-3));
  }
  CHECK(j["links"][0]["index"] == 1);
  CHECK(j["links"][0]["boundary"]["mass"].get<double>() == Approx(1.2));
  CHECK(j["links"][0]["boundary"]["first_moment"].get<double>() == 0.0);
  CHECK(j["links"][1]["z"].size() == 2);
  const Run table = run("modes '" + kPaper + "'");
  CHECK(table.status == 0);
  CHECK(table.out.find("15.91451") != std::string::npos);
  const Run csv = run("modes '" + kPaper + "' --format csv");
  CHECK(csv.out.rfind("link,mode,beta,omega,frequency_hz", 0) == 0);
}

TEST_CASE("flexlink simulate writes the CSV contract for every figure", "[cli][paper]") {
  const std::string expected =
      "t,theta1,theta2,delta1_1,delta1_2,delta2_1,delta2_2,dtheta1,dtheta2,ddelta1_1,ddelta1_2,"
      "ddelta2_1,"
      "ddelta2_2,tip_x,tip_y,energy,u1,u2,tip_deflection1,tip_deflection2";
  for (const char* fig : {"fig5", "fig6", "fig7", "fig8", "fig9", "fig10"}) {
    const fs::path csv = scratch() / (std::string(fig) + ".csv");
    const Run r = run("simulate '" + kPaper + "' --scenario " + fig + " -o '" + csv.string() + "'");
    INFO(fig << ": " << r.err);
    REQUIRE(r.status == 0);
    CHECK(r.err.find("integrator rk4") != std::string::npos);
    CHECK(r.err.find("RHS evaluations") != std::string::npos);
    CHECK(r.err.find(fig == std::string("fig5") || fig == std::string("fig6")
                         ? "relative energy drift"
                         : "energy change") != std::string::npos);
    std::string header;
    const auto rows = readCsv(csv, header);
    CHECK(header == expected);
    REQUIRE(rows.size() == 2001);
    CHECK(rows.back()[0] == Approx(2.0));
    double drift = 0.0;
    for (const auto& row : rows)
      drift = std::max(drift, std::abs(row[15] - rows[0][15]) / rows[0][15]);
    if (std::string(fig) == "fig5") CHECK(drift < 1e-5);
    if (std::string(fig) == "fig6")
      CHECK(drift < 1e-4);  // the 29 Hz mode at 1 ms (see test_simulation)
    if (std::string(fig) == "fig7" || std::string(fig) == "fig8") {
      for (std::size_t k = 1; k < rows.size(); ++k)
        CHECK(rows[k][15] <= rows[k - 1][15] * (1 + 1e-9));
    }
  }
  // full double precision: round-trip of the initial state
  std::string header;
  const auto fig6 = readCsv(scratch() / "fig6.csv", header);
  CHECK(fig6[0][2] == 1.5707963267948966);
  // CVODE through the command line
  const Run cv =
      run("simulate '" + kPaper +
          "' --scenario fig5 --integrator cvode --rtol 1e-10 --atol 1e-12 --duration 0.5 -o '" +
          (scratch() / "cv.csv").string() + "'");
  CHECK(cv.status == 0);
  CHECK(cv.err.find("integrator cvode") != std::string::npos);
  CHECK(readCsv(scratch() / "cv.csv", header).size() == 501);
  // default scenario to stdout
  const Run def = run("simulate '" + kPaper + "' --duration 0.01");
  CHECK(def.status == 0);
  CHECK(def.err.find("scenario fig9") != std::string::npos);
  CHECK(def.out.rfind(expected, 0) == 0);
}

TEST_CASE("flexlink simulate --plot and modes --plot draw PNG and SVG files", "[cli][plots]") {
  for (const char* ext : {".png", ".svg"}) {
    const fs::path plot = scratch() / (std::string("fig9") + ext);
    const Run r = run("simulate '" + kPaper + "' --scenario fig9 --duration 0.2 -o '" +
                      (scratch() / "p.csv").string() + "' --plot '" + plot.string() + "'");
    INFO(r.err);
    CHECK(r.status == 0);
    CHECK(fs::file_size(plot) > 1000);
    const fs::path modes = scratch() / (std::string("modes") + ext);
    CHECK(run("modes '" + kPaper + "' --plot '" + modes.string() + "'").status == 0);
    CHECK(fs::file_size(modes) > 1000);
  }
  CHECK(slurp(scratch() / "fig9.svg").find("<svg") != std::string::npos);
}

TEST_CASE("flexlink eval matches the library's B and h", "[cli]") {
  const std::string q = "0.3,1.1,0.02,-0.01,0.05,0.001", qd = "0.5,-0.4,0.2,0.1,-0.3,0.05";
  const Run r = run("eval '" + kPaper + "' --q " + q + " --qd " + qd + " --scenario fig7");
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);
  flexlink::ArmParameters p = flexlink::deLucaSiciliano1991Arm();
  p.damping = flexlink::Damping{{}, flexlink::Damping::Structural::SqrtStiffness, 0.1};
  const flexlink::Arm<2, 2> arm(p);
  Eigen::Matrix<double, 6, 1> qv, qdv;
  qv << 0.3, 1.1, 0.02, -0.01, 0.05, 0.001;
  qdv << 0.5, -0.4, 0.2, 0.1, -0.3, 0.05;
  const auto B = flexlink::inertia(arm, qv);
  const auto h = flexlink::bias(arm, qv, qdv);
  Eigen::Matrix<double, 6, 6> Bj, Dj;
  Eigen::Matrix<double, 6, 1> hj, Kj;
  for (int r2 = 0; r2 < 6; ++r2) {
    hj(r2) = j["h"][r2];
    Kj(r2) = j["K"][r2];
    for (int c = 0; c < 6; ++c) {
      Bj(r2, c) = j["B"][r2][c];
      Dj(r2, c) = j["D"][r2][c];
    }
  }
  CHECK(relativeError(Bj, B) < 1e-15);
  CHECK(relativeError(hj, h) < 1e-15);
  CHECK(relativeError(Kj, arm.stiffness()) < 1e-15);
  CHECK(relativeError(Dj, arm.damping()) < 1e-15);
  CHECK(j["energy"].get<double>() == Approx(flexlink::totalEnergy(arm, qv, qdv)).epsilon(1e-14));
  CHECK(j["tip"][0].get<double>() == Approx(flexlink::tipPosition(arm, qv)(0)).epsilon(1e-14));
  for (const char* key : {"q", "qd", "B", "h", "K", "D", "tip", "energy"}) CHECK(j.contains(key));
  CHECK(run("eval '" + kPaper + "' --q " + q + " --qd " + qd + " --format table").out.find("B =") !=
        std::string::npos);
}

TEST_CASE("flexlink modes --arm-sweep and --arm-at report the library's arm-level modes",
          "[cli][linearization]") {
  const Run r = run("modes '" + kPaper + "' --arm-sweep 2:-90deg:90deg:7 --format json");
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);
  REQUIRE(j["configurations"].size() == 7);
  const flexlink::Arm<2, 2> arm(flexlink::deLucaSiciliano1991Arm());
  for (const auto& row : j["configurations"]) {
    Eigen::Matrix<double, 6, 1> q = Eigen::Matrix<double, 6, 1>::Zero();
    q(1) = row["theta"][1].get<double>();
    CHECK(row["theta_deg"][1].get<double>() == Approx(q(1) * 180.0 / M_PI));
    const auto clamped = flexlink::armModes(arm, q, true), free = flexlink::armModes(arm, q, false);
    for (int k = 0; k < 4; ++k)
      CHECK(row["clamped_hz"][k].get<double>() == Approx(clamped.frequencyHz(k)).epsilon(1e-12));
    for (int k = 2; k < 6; ++k)
      CHECK(row["free_hz"][k].get<double>() == Approx(free.frequencyHz(k)).epsilon(1e-12));
  }
  // Sec. VI: the first clamped frequency rises from theta2 = 0 to +-90 degrees, symmetrically
  const auto& c = j["configurations"];
  CHECK(c[0]["clamped_hz"][0].get<double>() > c[3]["clamped_hz"][0].get<double>() + 0.03);
  CHECK(c[0]["clamped_hz"][0].get<double>() == Approx(c[6]["clamped_hz"][0].get<double>()));
  const Run table = run("modes '" + kPaper + "' --arm-at 0,90deg");
  CHECK(table.status == 0);
  CHECK(table.out.find("joints clamped") != std::string::npos);
  CHECK(table.out.find("0.4780") != std::string::npos);
  const Run csv = run("modes '" + kPaper + "' --arm-at 0,1.5707963267948966 --format csv");
  CHECK(csv.out.rfind("theta1,theta2,clamped1_hz", 0) == 0);
  for (const char* bad : {"--arm-sweep 3:0:90:2", "--arm-sweep 2:0:90", "--arm-at 1,2,3",
                          "--arm-sweep 2:0:90:1.5", "--arm-at 0,0 --arm-sweep 1:0:1:2"}) {
    const Run e = run("modes '" + kPaper + "' " + bad);
    CHECK(e.status == 2);
    CHECK(!e.err.empty());
  }
}

TEST_CASE("a vertical arm file: gravity in eval, energy-conserving release", "[cli][gravity]") {
  const std::string file = std::string(FLEXLINK_EXAMPLES) + "/vertical_two_link.yaml";
  const std::string q = "0.3,-0.4,0.002,-0.001,0.003,0.0001", qd = "0.5,-0.4,0.2,0.1,-0.3,0.05";
  const Run r = run("eval '" + file + "' --q " + q + " --qd " + qd);
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);
  const flexlink::Arm<2, 2> arm(flexlink::test::verticalPaperArm());
  Eigen::Matrix<double, 6, 1> qv, qdv;
  qv << 0.3, -0.4, 0.002, -0.001, 0.003, 0.0001;
  qdv << 0.5, -0.4, 0.2, 0.1, -0.3, 0.05;
  CHECK(j["energy"].get<double>() == Approx(flexlink::totalEnergy(arm, qv, qdv)).epsilon(1e-14));
  CHECK(std::abs(flexlink::gravitationalEnergy(arm, qv)) > 0.1);  // the comparison sees gravity
  const fs::path out = scratch() / "release.csv";
  const Run sim = run("simulate '" + file + "' -o '" + out.string() + "'");
  REQUIRE(sim.status == 0);
  std::string header;
  const auto rows = readCsv(out, header);
  double lowest = 0.0, drift = 0.0;
  for (const auto& row : rows) {
    lowest = std::min(lowest, row[1]);
    drift = std::max(drift, std::abs(row[15] - rows.front()[15]));  // energy, before u1, u2
  }
  CHECK(lowest < -1.0);  // it fell
  CHECK(drift < 1e-7);   // [J], with U_g in the energy column
  std::string text = slurp(file);
  text.replace(text.find("[0.0, -9.81]"), 12, "[-9.81]");
  expectBadInput("gravity", text, "simulate", {"gravity.yaml:", "gravity", "expected 2 numbers"});
}

TEST_CASE("model: nonlinear, joint_motion and the u columns from YAML", "[cli][nonlinear]") {
  const std::string file = std::string(FLEXLINK_EXAMPLES) + "/nonlinear_two_link.yaml";
  const Run modes = run("modes '" + file + "'");
  REQUIRE(modes.status == 0);
  CHECK(modes.out.find("model: nonlinear") != std::string::npos);
  // five times the paper's torque: the full 2 s, the tip within reach, u columns = the input
  const fs::path big = scratch() / "fig9_1Nm.csv";
  const Run r = run("simulate '" + file + "' --scenario fig9_1Nm -o '" + big.string() + "'");
  INFO(r.err);
  REQUIRE(r.status == 0);
  std::string header;
  const auto rows = readCsv(big, header);
  REQUIRE(rows.size() == 201);
  const int N = 10;
  CHECK(header.find(",energy,u1,u2,tip_deflection1,tip_deflection2") != std::string::npos);
  double reach = 0.0;
  for (const auto& row : rows) reach = std::max(reach, std::hypot(row[1 + 2 * N], row[2 + 2 * N]));
  CHECK(reach < 1.0 + 1e-3);           // (second-order inextensibility, docs/models.md)
  CHECK(rows[10][4 + 2 * N] == 1.0);   // u1 at t = 0.1 s
  CHECK(rows[60][5 + 2 * N] == -1.0);  // u2 at t = 0.6 s
  CHECK(rows[150][4 + 2 * N] == 0.0);  // off after 1 s
  // prescribed joint motion: joints where the motion puts them, torques in the u columns
  const auto scenarioRows = [&](const std::string& scenario) {
    const fs::path csv = scratch() / (scenario + ".csv");
    const Run r =
        run("simulate '" + file + "' --scenario " + scenario + " -o '" + csv.string() + "'");
    INFO(scenario << ": " << r.err);
    REQUIRE(r.status == 0);
    return readCsv(csv, header);
  };
  const auto path = scenarioRows("move");
  REQUIRE(path.size() == 151);
  CHECK(path.back()[1] == Approx(1.0).epsilon(1e-14));
  CHECK(path.back()[2] == Approx(-0.5).epsilon(1e-14));
  CHECK(std::abs(path[50][4 + 2 * N]) > 0.1);  // u1 mid-motion
  // the same motion under CVODE: the same joints, deflections and torques to its tolerance
  const auto pathCvode = scenarioRows("move_cvode");
  REQUIRE(pathCvode.size() == path.size());
  for (std::size_t k = 0; k < path.size(); k += 10) {
    CHECK(pathCvode[k][1] == path[k][1]);                                  // theta1, exactly
    CHECK(std::abs(pathCvode[k][3] - path[k][3]) < 1e-6);                  // delta11
    CHECK(std::abs(pathCvode[k][4 + 2 * N] - path[k][4 + 2 * N]) < 1e-5);  // u1
  }
  // a table of joint samples (minimum jerk, quintic between the rows)
  const auto pathTable = scenarioRows("move_table");
  REQUIRE(pathTable.size() == 101);
  const double s = 0.3, jerk = 10 * s * s * s - 15 * s * s * s * s + 6 * s * s * s * s * s;
  CHECK(pathTable[30][1] == Approx(jerk).epsilon(1e-12));  // theta1 at 0.3 s
  CHECK(pathTable.back()[2] == Approx(-0.5).epsilon(1e-14));
  // the same file under the first-order model stops on fig9 and says why
  std::string text = slurp(file);
  text.replace(text.find("model: nonlinear"), 16, "model: first_order");
  const fs::path yaml = scratch() / "first_order4.yaml";
  std::ofstream(yaml) << text;
  const Run f = run("simulate '" + yaml.string() + "' --scenario fig9 -o '" +
                    (scratch() / "fo.csv").string() + "'");
  INFO(f.err);
  CHECK(f.status == 1);
  CHECK(f.err.find("B(q) is not positive definite at t = ") != std::string::npos);
  CHECK(f.err.find("try model: geometrically_exact") != std::string::npos);
  // joint_motion refuses a torque beside it; a table names its bad row
  std::string both = slurp(file);
  both.replace(both.find("    joint_motion:"), 0,
               "    torque: {type: constant, value: [0.1, 0.1]}\n");
  expectBadInput("both", both, "simulate", {"both.yaml:", "joint_motion", "not both"});
  std::string backwards = slurp(file);
  backwards.replace(backwards.find("times: [0.0, 0.5, 1.0]"), 22, "times: [0.0, 0.5, 0.5]");
  expectBadInput("backwards", backwards, "simulate",
                 {"backwards.yaml:", "joint_motion.times[2]", "increase"});
}

TEST_CASE("bad input: exit code 2, one message with line and key, no output touched",
          "[cli][errors]") {
  expectBadInput("typo", paperArmWith("density: 0.2, rigidity", "densty: 0.2, rigidity"),
                 "simulate", {"typo.yaml:5:", "links[0].densty", "unknown key"});
  expectBadInput("missing",
                 paperArmWith("density: 0.2, rigidity: 1.0, modes: 2, hub_mass: 1.0, hub_inertia: "
                              "0.1}\n  - {length: 0.5, density: 0.2, rigidity: 1.0,",
                              "density: 0.2, rigidity: 1.0, modes: 2, hub_mass: 1.0, hub_inertia: "
                              "0.1}\n  - {length: 0.5, density: 0.2,"),
                 "simulate", {"missing.yaml:6:", "links[1].rigidity", "missing required key"});
  expectBadInput("type", paperArmWith("length: 0.5", "length: half"), "simulate",
                 {"type.yaml:5:", "links[0].length", "expected a number"});
  expectBadInput("nonpositive", paperArmWith("length: 0.5", "length: -0.5"), "simulate",
                 {"nonpositive.yaml:5:", "links[0].length", "positive", "-0.5"});
  expectBadInput("negative", paperArmWith("hub_mass: 1.0", "hub_mass: -1"), "simulate",
                 {"negative.yaml:5:", "links[0].hub_mass", "expected a number in [0, 1000000]"});
  expectBadInput("nonfinite", paperArmWith("rigidity: 1.0", "rigidity: .nan"), "simulate",
                 {"nonfinite.yaml:5:", "links[0].rigidity", "finite"});
  expectBadInput("inf", paperArmWith("payload: {mass: 0.1", "payload: {mass: .inf"), "modes",
                 {"inf.yaml:7:", "payload.mass", "finite"});
  expectBadInput("length", paperArmWith("q: [0, 0, 0, 0, 0.1, 0.002]", "q: [0, 0, 0, 0, 0.1]"),
                 "simulate",
                 {"length.yaml:14:", "scenarios.fig5.initial.q", "expected 6 numbers, got 5"});
  expectBadInput(
      "integrator",
      paperArmWith(
          "integrator: {type: rk4, step: 0.001}\n    duration: 2.0\n    output_step: 0.001\n  fig6",
          "integrator: {type: euler, step: 0.001}\n    duration: 2.0\n    output_step: 0.001\n  "
          "fig6"),
      "simulate", {"integrator.yaml:15:", "scenarios.fig5.integrator.type", "rk4", "euler"});
  expectBadInput("malformed", paperArmWith("links:", "links: [\n"), "simulate",
                 {"malformed.yaml:", "malformed YAML"});
  expectBadInput("scenario", slurp(kPaper), "simulate", {"unknown scenario 'nope'", "fig5"},
                 "--scenario nope");
  expectBadInput("cliintegrator", slurp(kPaper), "simulate", {"--integrator", "euler"},
                 "--integrator euler");
  expectBadInput(
      "torque",
      paperArmWith("amplitude: [0.2, 0.2], switch_time: 0.5", "amplitude: [0.2], switch_time: 0.5"),
      "simulate", {"torque.yaml:", "scenarios.fig9.torque.amplitude", "expected 2 numbers"});
}

TEST_CASE("help, version and usage errors", "[cli]") {
  const Run help = run("--help");
  CHECK(help.status == 0);
  CHECK(help.out.find("flexlink modes") != std::string::npos);
  CHECK(run("--version").out.find("flexlink 0.1.0") != std::string::npos);
  for (const char* cmd : {"modes", "simulate", "eval"}) {
    const Run r = run(std::string(cmd) + " --help");
    CHECK(r.status == 0);
    CHECK(r.out.find(std::string("flexlink ") + cmd) != std::string::npos);
  }
  CHECK(run("").status == 2);
  CHECK(run("frobnicate x.yaml").status == 2);
  CHECK(run("modes").status == 2);
  CHECK(run("modes '" + kPaper + "' --bogus 1").status == 2);
  CHECK(run("modes /nonexistent.yaml").status == 2);
  CHECK(run("eval '" + kPaper + "' --q 1,2 --qd 1,2").status == 2);
  // a failure during a run: exit 1, the samples up to then kept
  const fs::path yaml = scratch() / "unstable.yaml";
  std::ofstream(yaml)
      << "links:\n  - {length: 0.5, density: 0.2, rigidity: 1.0, modes: 10, hub_inertia: 0.1}\n"
         "payload: {mass: 0.1}\nscenarios:\n  blowup:\n    initial: {q: [0, 0.01, 0, 0, 0, 0, 0, "
         "0, 0, 0, 0]}\n"
         "    integrator: {type: rk4, step: 0.001}\n";
  const fs::path csv = scratch() / "unstable.csv";
  const Run r = run("simulate '" + yaml.string() + "' -o '" + csv.string() + "'");
  INFO(r.err);
  CHECK(r.status == 1);
  CHECK(r.err.find("non-finite") != std::string::npos);
  CHECK(fs::exists(csv));
}

TEST_CASE("flexlink simulate options for experiments: --set, --q0, --format json, --opt=value",
          "[cli]") {
  const fs::path a = scratch() / "opt_a.csv", b = scratch() / "opt_b.csv";
  // --opt=value is --opt value
  REQUIRE(run("simulate '" + kPaper + "' --scenario fig9 --duration 0.2 -o '" + a.string() + "'")
              .status == 0);
  REQUIRE(
      run("simulate '" + kPaper + "' --scenario=fig9 --duration=0.2 --output='" + b.string() + "'")
          .status == 0);
  CHECK(slurp(a) == slurp(b));
  // --set: the file's own value changes nothing, another value changes the run
  REQUIRE(run("simulate '" + kPaper +
              "' --scenario fig9 --duration 0.2 --set payload.mass=0.1 -o '" + b.string() + "'")
              .status == 0);
  CHECK(slurp(a) == slurp(b));
  const Run heavy = run("simulate '" + kPaper +
                        "' --scenario fig9 --duration 0.2 --set payload.mass=0.3 "
                        "--set 'scenarios.fig9.torque.amplitude=[0.1, 0.1]' -o '" +
                        b.string() + "'");
  REQUIRE(heavy.status == 0);
  std::string header;
  const auto rows = readCsv(b, header);
  CHECK(rows[1][16] == 0.1);  // u1 from the overridden amplitude
  CHECK(slurp(a) != slurp(b));
  std::ofstream(b) << "previous contents\n";
  const Run bad = run("simulate '" + kPaper + "' --set links[0].modes=0.5 -o '" + b.string() + "'");
  CHECK(bad.status == 2);
  CHECK(bad.err.find("(override): links[0].modes: expected a whole number") != std::string::npos);
  CHECK(slurp(b) == "previous contents\n");
  CHECK(run("simulate '" + kPaper + "' --set nokey").status == 2);
  // --q0 / --qd0: the first sample is the given state
  const Run q0 =
      run("simulate '" + kPaper +
          "' --scenario fig5 --duration 0.01 --q0 0,0.5,0,0,0.01,0 --qd0 0.1,0,0,0,0,0 -o '" +
          b.string() + "'");
  REQUIRE(q0.status == 0);
  const auto start = readCsv(b, header);
  CHECK(start[0][2] == 0.5);
  CHECK(start[0][5] == 0.01);
  CHECK(start[0][7] == 0.1);
  const Run short_q0 = run("simulate '" + kPaper + "' --q0 0,0 -o '" + b.string() + "'");
  CHECK(short_q0.status == 2);
  CHECK(short_q0.err.find("--q0: expected 6 comma-separated numbers") != std::string::npos);
  // --format json holds the same numbers as the CSV
  const Run json = run("simulate '" + kPaper + "' --scenario fig9 --duration 0.2 --format json");
  REQUIRE(json.status == 0);
  const auto j = nlohmann::json::parse(json.out);
  CHECK(j["scenario"] == "fig9");
  CHECK(j["model"] == "first_order");
  REQUIRE(j["columns"].size() == 20);
  CHECK(j["columns"][19] == "tip_deflection2");
  const auto csvRows = readCsv(a, header);
  REQUIRE(j["data"].size() == csvRows.size());
  for (std::size_t k = 0; k < csvRows.size(); k += 50)
    for (std::size_t c = 0; c < 20; ++c) CHECK(j["data"][k][c].get<double>() == csvRows[k][c]);
  CHECK(run("simulate '" + kPaper + "' --format xml").status == 2);
}

TEST_CASE("flexlink simulate refuses options that do not apply; runs a file without scenarios",
          "[cli]") {
  const Run rtol = run("simulate '" + kPaper + "' --scenario fig9 --rtol 1e-6");
  CHECK(rtol.status == 2);
  CHECK(rtol.err.find("rtol / atol: CVODE tolerances; this run integrates with rk4") !=
        std::string::npos);
  const Run dt = run("simulate '" + kPaper + "' --scenario fig9 --integrator cvode --dt 1e-3");
  CHECK(dt.status == 2);
  CHECK(dt.err.find("dt: the RK4 step; this run integrates with cvode") != std::string::npos);
  const Run twice = run("simulate '" + kPaper + "' --scenario fig9 --scenario fig5");
  CHECK(twice.status == 2);
  CHECK(twice.err.find("option --scenario given twice") != std::string::npos);
  const fs::path bare = scratch() / "bare.yaml";
  std::ofstream(bare) << "links:\n  - {length: 1.0, density: 0.5, rigidity: 5.0, modes: 3, "
                         "hub_inertia: 0.2}\n";
  const Run free = run("simulate '" + bare.string() + "' --q0 0,0.01,0,0 --duration 0.05");
  INFO(free.err);
  REQUIRE(free.status == 0);
  CHECK(free.err.find("scenario free, integrator rk4 on Arm<1, 3>") != std::string::npos);
  CHECK(std::count(free.out.begin(), free.out.end(), '\n') == 52);  // header + 51 samples
}

TEST_CASE("flexlink sweep writes one row per case; shards concatenate to the table", "[cli]") {
  const std::string sweepFile = std::string(FLEXLINK_EXAMPLES) + "/sweeps/fig9_payload_torque.yaml";
  const fs::path all = scratch() / "sweep_all.csv";
  const Run r =
      run("sweep '" + kPaper + "' '" + sweepFile + "' -o '" + all.string() + "' --jobs 2");
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK(r.err.find("32 rows") != std::string::npos);
  const std::string table = slurp(all);
  CHECK(std::count(table.begin(), table.end(), '\n') == 33);
  CHECK(table.rfind("index,model,payload.mass,scenarios.fig9.torque.amplitude,status,", 0) == 0);
  CHECK(table.find(",failed,") != std::string::npos);  // first-order failures are rows
  std::string joined;
  for (int i = 0; i < 3; ++i) {
    const fs::path part = scratch() / ("sweep_" + std::to_string(i) + ".csv");
    REQUIRE(run("sweep '" + kPaper + "' '" + sweepFile + "' --jobs 1 --shard " + std::to_string(i) +
                "/3 -o '" + part.string() + "'")
                .status == 0);
    joined += slurp(part);
  }
  CHECK(joined == table);
  for (const char* bad : {"--shard 3/3", "--shard 1", "--shard a/b", "--jobs 0", "--jobs 1.5"}) {
    const Run e = run("sweep '" + kPaper + "' '" + sweepFile + "' " + bad);
    CHECK(e.status == 2);
  }
  CHECK(run("sweep '" + kPaper + "'").status == 2);  // no sweep file
}

TEST_CASE("elastic joints from the arm file: motor columns, motor torques, refusals by key",
          "[cli][joints]") {
  const std::string file = std::string(FLEXLINK_EXAMPLES) + "/elastic_joints.yaml";
  const fs::path csv = scratch() / "elastic_fig9.csv";
  const Run r = run("simulate '" + file + "' -o '" + csv.string() + "'");
  INFO(r.err);
  REQUIRE(r.status == 0);
  std::string header;
  const auto rows = readCsv(csv, header);
  REQUIRE(rows.size() == 2001);
  const int N = 8;  // theta1, theta2, four deflections, theta_m1, theta_m2
  CHECK(header.rfind("t,theta1,theta2,delta1_1,delta1_2,delta2_1,delta2_2,theta_m1,theta_m2,"
                     "dtheta1,",
                     0) == 0);
  CHECK(header.find(",dtheta_m2,tip_x,tip_y,energy,u1,u2,tip_deflection1,tip_deflection2") !=
        std::string::npos);
  CHECK(rows[100][4 + 2 * N] == 0.004);   // u1 at 0.1 s: the motor torque of the file
  CHECK(rows[700][5 + 2 * N] == -0.004);  // u2 at 0.7 s
  // the run equals the library's on the same parameters (the CLI's plumbing: columns, inputs)
  // to the tolerances (the CLI is built for this processor, FLEXLINK_NATIVE: other roundings
  // that CVODE's step control amplifies, 1e-8 relative here)
  const flexlink::tools::ArmFile arm = flexlink::tools::readArmFile(file);
  const flexlink::tools::Scenario& s = arm.scenario("fig9");
  flexlink::ArmParameters p = arm.arm;
  p.damping = s.damping;
  const flexlink::ElasticJointArm<flexlink::DynamicArm> library(p);
  flexlink::Trajectory<flexlink::ElasticJointArm<flexlink::DynamicArm>> expected;
  flexlink::simulateCvode(library, s.q0, s.qd0, *s.torque, s.cvodeOptions(), expected,
                          s.torque->discontinuities());
  REQUIRE(expected.size() == rows.size());
  for (const std::size_t k : {std::size_t{500}, std::size_t{2000}}) {
    for (int c = 0; c < N; ++c) {
      INFO("row " << k << ", column " << c + 1);
      CHECK(rows[k][1 + c] == Approx(expected.q[k](c)).epsilon(1e-6).margin(1e-9));
      CHECK(rows[k][1 + N + c] == Approx(expected.qd[k](c)).epsilon(1e-6).margin(1e-7));
    }
  }
  // the gear's output follows the link within the twist tau / k: a few mrad here
  double twist = 0.0;
  for (const auto& row : rows) twist = std::max(twist, std::abs(row[7] / 50.0 - row[1]));
  CHECK(twist > 1e-3);
  CHECK(twist < 2e-2);

  // arm-level modes at a held posture, motors clamped and free: the library's
  const Run modes = run("modes '" + file + "' --arm-at 0.5,-0.3 --format json");
  INFO(modes.err);
  REQUIRE(modes.status == 0);
  const auto json = nlohmann::json::parse(modes.out);
  CHECK(json["clamped"] == "motors");
  const auto& row = json["configurations"][0];
  const auto held = flexlink::holdingEquilibrium(library, Eigen::Vector2d(0.5, -0.3));
  const auto clamped = flexlink::armModes(library, held.q, true);
  const auto unclamped = flexlink::armModes(library, held.q, false);
  REQUIRE(row["clamped_hz"].size() == 6);
  REQUIRE(row["free_hz"].size() == 8);
  for (int k = 0; k < 6; ++k)
    CHECK(row["clamped_hz"][k].get<double>() ==
          Approx(clamped.frequencyHz(k)).epsilon(1e-9).margin(1e-12));
  for (int k = 0; k < 8; ++k)
    CHECK(row["free_hz"][k].get<double>() ==
          Approx(unclamped.frequencyHz(k)).epsilon(1e-9).margin(1e-9));
  CHECK(row["holding_torque"][0].get<double>() == Approx(held.u(0)).margin(1e-15));

  // eval at a state x = (q, theta_m) of the damped scenario: the mass matrix, and terms that
  // rebuild the library's forward dynamics through M x'' = (Q tau - h - K q - D q', -tau/r - f)
  {
    const Run e = run("eval '" + file + "' --scenario motor_pd --q 0.3,-0.2,2e-3,-1e-3,1e-3,5e-4," +
                      "15.5,-9.8 --qd 0.5,-0.4,0.01,0.02,-0.03,0.01,24,-21");
    INFO(e.err);
    REQUIRE(e.status == 0);
    const auto j = nlohmann::json::parse(e.out);
    const auto vector = [](const nlohmann::json& v) {
      Eigen::VectorXd out(static_cast<Eigen::Index>(v.size()));
      for (std::size_t i = 0; i < v.size(); ++i)
        out(static_cast<Eigen::Index>(i)) = v[i].get<double>();
      return out;
    };
    const auto matrix = [&](const nlohmann::json& m) {
      Eigen::MatrixXd out(static_cast<Eigen::Index>(m.size()), static_cast<Eigen::Index>(m.size()));
      for (std::size_t r = 0; r < m.size(); ++r)
        out.row(static_cast<Eigen::Index>(r)) = vector(m[r]).transpose();
      return out;
    };
    flexlink::ArmParameters pd = arm.arm;
    pd.damping = arm.scenario("motor_pd").damping;
    const flexlink::ElasticJointArm<flexlink::DynamicArm> damped(pd);
    const Eigen::VectorXd x = vector(j["q"]), xd = vector(j["qd"]);
    REQUIRE(x.size() == N);
    const Eigen::MatrixXd M = matrix(j["B"]), D = matrix(j["D"]);
    CHECK((M - flexlink::inertia(damped, x)).norm() <= 1e-12 * M.norm());
    const Eigen::VectorXd h = vector(j["h"]), K = vector(j["K"]);
    const Eigen::VectorXd tau = vector(j["joint_torque"]), f = vector(j["motor_friction"]);
    REQUIRE(D.rows() == 6);
    CHECK(D.norm() > 0.0);
    CHECK(h.tail(2).isZero(0.0));  // the rotors add no velocity terms
    Eigen::VectorXd rhs(N);
    rhs.head(6) = -h.head(6) - K.cwiseProduct(x.head(6)) - D * xd.head(6);
    rhs.head(2) += tau;
    rhs.tail(2) = -tau / 50.0 - f;
    const Eigen::VectorXd xdd = M.ldlt().solve(rhs);
    const Eigen::VectorXd expected =
        flexlink::forwardDynamics(damped, x, xd, Eigen::Vector2d::Zero());
    CHECK((xdd - expected).norm() <= 1e-9 * expected.norm());
    CHECK(tau(0) == Approx(50.0 * (15.5 / 50.0 - 0.3) + 0.05 * (24.0 / 50.0 - 0.5)));
    CHECK(j["energy"].get<double>() == Approx(flexlink::totalEnergy(damped, x, xd)).epsilon(1e-12));
    const Run table =
        run("eval '" + file + "' --format table --q 0,0,0,0,0,0,0,0 --qd " + "0,0,0,0,0,0,0,0");
    CHECK(table.status == 0);
    CHECK(table.out.find("joint torque =") != std::string::npos);
  }

  const std::string text = slurp(file);
  const auto without = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    const auto at = t.find(from);
    REQUIRE(at != std::string::npos);
    return t.replace(at, from.size(), to);
  };
  expectBadInput("mixed_joints", without(",\n     joint: *gear}", "}"), "simulate",
                 {"mixed_joints.yaml:", "links[1]", "all rigid or all elastic"});
  expectBadInput("joint_stiffness", without("stiffness: 50.0", "stiffness: -5"), "simulate",
                 {"joint_stiffness.yaml:", "links[0].joint.stiffness", "-5"});
  expectBadInput("joint_key", without("gear_ratio: 50", "gear_raito: 50"), "simulate",
                 {"joint_key.yaml:", "links[0].joint.gear_raito", "gear_ratio"});
  expectBadInput("joint_coupling", without("rotor_coupling: complete", "rotor_coupling: full"),
                 "simulate", {"joint_coupling.yaml:", "rotor_coupling", "reduced"});
  expectBadInput("joint_computed",
                 without("controller: {type: pd,", "controller: {type: computed_torque,"),
                 "simulate", {"joint_computed.yaml:", "controller.type", "rigid joints"});
  expectBadInput("rigid_coupling", slurp(kPaper) + "rotor_coupling: reduced\n", "simulate",
                 {"rigid_coupling.yaml:", "rotor_coupling", "has none"});
}
