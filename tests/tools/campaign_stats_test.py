"""The campaign report's statistics against values worked out by hand from their definitions."""

import os
import sys
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "tools"))
from campaign_stats import percentile, wilson_interval  # noqa: E402


class Percentile(unittest.TestCase):
    def test_interpolates_between_ranks(self):
        v = [float(x) for x in range(1, 21)]  # 20 runs: 1..20
        self.assertAlmostEqual(percentile(v, 50), 10.5)
        # rank 0.95 * 19 = 18.05: between the 19th (19) and the 20th (20) values.
        self.assertAlmostEqual(percentile(v, 95), 19.05)
        self.assertLess(percentile(v, 95), max(v))
        self.assertAlmostEqual(percentile(v, 99), 19.81)
        self.assertAlmostEqual(percentile([3.0, 1.0, 2.0], 50), 2.0)  # unsorted input

    def test_one_value_and_none(self):
        self.assertEqual(percentile([0.4], 95), 0.4)
        self.assertIsNone(percentile([], 50))


class Wilson(unittest.TestCase):
    def test_nineteen_of_twenty(self):
        # 19 of 20: centre (0.95 + z^2/40) / (1 + z^2/20) = 0.8775, half-width 0.1136.
        lo, hi = wilson_interval(19, 20)
        self.assertAlmostEqual(lo, 0.7639, places=3)
        self.assertAlmostEqual(hi, 0.9911, places=3)

    def test_all_and_none(self):
        lo, hi = wilson_interval(20, 20)
        self.assertAlmostEqual(hi, 1.0)
        self.assertAlmostEqual(lo, 0.8389, places=3)
        lo, hi = wilson_interval(0, 1000)
        self.assertAlmostEqual(lo, 0.0)
        self.assertAlmostEqual(hi, 0.00383, places=4)
        self.assertEqual(wilson_interval(0, 0), (0.0, 1.0))


if __name__ == "__main__":
    unittest.main()
