"""A flight that got no answers (the station never replied, the marker was never seen) still
gets its figures and its demo table, which says why it did not land."""

import contextlib
import io
import os
import sys
import tempfile
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "tools"))
import demo  # noqa: E402
import plot_flight  # noqa: E402

FLIGHT = "t,x,y,z,yaw,target_x,target_y,target_z,target_psi,target_vx,target_vy,x_d,y_d,z_d,state,motors_on,detected\n"
ANSWERS = ("seq,t_capture,t_applied,state,detected,filter_valid,marker_id,meas_x,meas_y,meas_z,meas_psi,"
           "pred_x,pred_y,pred_z,pred_psi,pred_vx,pred_vy,pred_vz,pred_omega,horizon_s,sigma_x,sigma_y,"
           "truth_x,truth_y,truth_z,truth_psi,drone_x,drone_y,drone_z\n")


class NoAnswers(unittest.TestCase):
    def test_the_figures_are_drawn(self):
        with tempfile.TemporaryDirectory() as run:
            with open(os.path.join(run, "flight.csv"), "w") as f:
                f.write(FLIGHT)
                for i in range(50):
                    t = 0.02 * i
                    state = "Search" if i > 25 else "TakeOff"
                    f.write(f"{t},0,0,{-0.02 * i},0,1,0,-0.2,0,0.15,0,0,0,-1.5,{state},1,0\n")
            with open(os.path.join(run, "answers.csv"), "w") as f:
                f.write(ANSWERS)
            written = plot_flight.plot_run(run)
            self.assertEqual(len(written), 6)
            for path in written:
                self.assertGreater(os.path.getsize(path), 1000, path)

    def test_the_table_says_why(self):
        summary = {"scenario": "paper_moving", "seed": 3, "landed": False,
                   "outcome": "not landed after 60 s (in Search)", "touchdown_error_m": None,
                   "touchdown_offset_m": [None, None], "touchdown_speed_mps": None, "time_to_land_s": None,
                   "prediction_mean_m": [None, None], "prediction_rms_m": [None, None],
                   "paper_error_mean_m": [None, None], "paper_error_rms_m": [None, None], "detection_rate": None,
                   "vision_mean_m": [None, None], "vision_rms_m": [None, None],
                   "latency_p50_ms": None, "latency_p99_ms": None, "frames_sent": 600, "answers": 0,
                   "sim_time_s": 60.0, "wall_time_s": 12.0, "start_wait_s": 0.2, "real_time_factor": 5.0,
                   "control_loop": {"cycles": 11000, "rate_hz": 199.8, "jitter_p50_us": 90, "jitter_p99_us": 1400,
                                    "jitter_max_us": 4700, "overruns": 0, "skipped": 0}}
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            demo.print_table(summary, "/tmp/run")
        text = out.getvalue()
        self.assertIn("NOT LANDED: not landed after 60 s (in Search)", text)
        self.assertIn("prediction error x    ours: mean none m", text)
        self.assertIn("the paper's: mean none m", text)
        self.assertIn("./alight demo --scenario lab_moving", text)
        self.assertIn("600 sent, 0 answered", text)
        self.assertIn("vision error          x mean none m", text)
        self.assertIn("control loop          199.8 Hz, jitter p50 90 us, p99 1400 us, 0 overruns", text)


if __name__ == "__main__":
    unittest.main()
