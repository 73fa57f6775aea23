"""The scenario table of `./alight campaign --all`: its rows from reports (one where no run
landed among them), the block it replaces, and the documented block, which must
have a row for every scenario in config/scenarios/."""

import os
import sys
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "tools"))
import alight_sim  # noqa: E402
import campaign_table  # noqa: E402
from campaign_table import BEGIN, END  # noqa: E402


def report(name, landed, runs, failures=()):
    none = {"median": None, "p95": None, "p99": None, "max": None}
    r = {"scenario": name, "runs": runs, "landed": landed, "success_rate_95": [0.8389, 1.0],
         "touchdown_error_m": dict(none), "prediction_mean_x_m": {"median": None},
         "prediction_mean_y_m": {"median": None}, "prediction_rms_x_m": dict(none),
         "prediction_rms_y_m": dict(none), "paper_error_mean_x_m": {"median": None},
         "paper_error_mean_y_m": {"median": None}, "touchdown_speed_mps": dict(none), "time_to_land_s": dict(none),
         "failures": list(failures)}
    if landed:
        r["touchdown_error_m"] = {"median": 0.0213, "p95": 0.0391, "p99": 0.0402, "max": 0.0405}
        r["prediction_mean_x_m"] = {"median": -0.0301}
        r["prediction_mean_y_m"] = {"median": 0.0042}
        r["prediction_rms_x_m"]["median"] = 0.035
        r["prediction_rms_y_m"]["median"] = 0.005
        r["paper_error_mean_x_m"] = {"median": 0.0218}
        r["paper_error_mean_y_m"] = {"median": -0.0032}
        r["touchdown_speed_mps"]["median"] = 1.513
        r["time_to_land_s"]["median"] = 12.31
    return r


class Table(unittest.TestCase):
    def test_rows_failures_and_a_scenario_where_nothing_landed(self):
        fail = {"seed": 7, "outcome": "not landed after 60 s (in Search)",
                "replay": "./alight demo --scenario dark --seed 7 --lockstep"}
        block = campaign_table.table([(report("paper_moving", 20, 20), "moving"), (report("dark", 0, 1, [fail]), "dark")],
                                     "20 seeds of each.")
        lines = block.splitlines()
        self.assertEqual(lines[0], BEGIN)
        self.assertEqual(lines[-1], END)
        self.assertIn("| `paper_moving`: moving | 20/20 (84–100 %) | 2.1 / 3.9 / 4.0 / 4.0 cm | 1.51 m/s | -0.030, +0.004 m "
                      "| 0.035, 0.005 m | +0.022, -0.003 m | 12.3 s |", lines)
        self.assertIn("| `dark`: dark | 0/1 (84–100 %) | – / – / – / – cm | – | –, – m | –, – m | –, – m | – |", lines)
        self.assertIn("- `dark`, 1 run: not landed after 60 s (in Search). Seed 7. "
                      "`./alight demo --scenario dark --seed 7 --lockstep`", lines)
        self.assertEqual(campaign_table.scenarios_in_block(block), ["paper_moving", "dark"])

    def test_failures_of_one_reason_share_a_line_with_their_seeds(self):
        fails = [{"seed": k, "outcome": "crashed", "replay": f"./alight demo --scenario s --seed {k} --lockstep"}
                 for k in (3, 9, 12)]
        other = {"seed": 5, "outcome": "not landed", "replay": "./alight demo --scenario s --seed 5 --lockstep"}
        block = campaign_table.table([(report("s", 16, 20, fails[:2] + [other] + fails[2:]), "s")], "20 seeds.")
        lines = block.splitlines()
        self.assertIn("- `s`, 3 runs: crashed. Seeds 3, 9, 12. `./alight demo --scenario s --seed 3 --lockstep`", lines)
        self.assertIn("- `s`, 1 run: not landed. Seed 5. `./alight demo --scenario s --seed 5 --lockstep`", lines)

    def test_every_run_landed_is_said(self):
        block = campaign_table.table([(report("paper_static", 3, 3), "static")], "3 seeds.")
        self.assertIn("Every run landed.", block)


class Block(unittest.TestCase):
    def test_replaces_only_the_block(self):
        text = f"# Title\n\nbefore\n{BEGIN}\nold table\n{END}\nafter\n"
        out = campaign_table.replace_block(text, f"{BEGIN}\nnew\n{END}\n")
        self.assertEqual(out, f"# Title\n\nbefore\n{BEGIN}\nnew\n{END}\nafter\n")

    def test_a_missing_or_doubled_marker_is_an_error(self):
        for text in ("no block", f"{BEGIN}\nonly the start", f"{END}\n{BEGIN}\n",
                     f"{BEGIN}\n{END}\n{BEGIN}\n{END}\n"):
            with self.assertRaises(ValueError):
                campaign_table.replace_block(text, "x")

    def test_the_documented_table_has_every_scenario(self):
        with open(os.path.join(ROOT, campaign_table.DOC)) as f:
            text = f.read()
        campaign_table.replace_block(text, "")  # the block is there, once
        self.assertEqual(sorted(campaign_table.scenarios_in_block(text)), alight_sim.scenario_names(),
                         campaign_table.DOC + "'s scenario table is out of date: ./alight campaign --all --runs 20 --docs")


if __name__ == "__main__":
    unittest.main()
