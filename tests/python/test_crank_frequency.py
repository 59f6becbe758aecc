"""gmp-fom's slider-crank rod under rotation against an independent model: the rod's bending
frequency at rest against the pinned-pinned closed form, and its shift at 150 rad/s against a
chain of point masses (jobs/chain_model.py: lumped masses, discrete elastica, explicit Verlet;
no code or formulation shared with gmp). Both frequencies come from the free vibration that a fast
start leaves (jobs/crank_frequency.py). Needs GMP_BIN_DIR and GMP_SOURCE_DIR."""
import os
import sys
import tempfile
import unittest
from concurrent.futures import ProcessPoolExecutor

sys.path.insert(0, os.path.join(os.environ["GMP_SOURCE_DIR"], "jobs"))
import crank_frequency as cf  # noqa: E402


class CrankFrequency(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        with tempfile.TemporaryDirectory() as work, ProcessPoolExecutor(2) as pool:
            cls.full = cf.frequency_of(cf.run_full(os.environ["GMP_BIN_DIR"], os.environ["GMP_SOURCE_DIR"], work))
            cls.chain = cf.frequency_of(cf.run_chain(40, pool))

    def test_rest_frequency_is_the_pinned_pinned_beams(self):
        # The block moves the axial modes, not the bending ones (the case file); at 10 rad/s the
        # shift is (10/150)² of the one at speed, 3e-3 Hz. Measured: 203.187 against 203.191.
        self.assertAlmostEqual(self.full[10.0], cf.PINNED_PINNED_HZ, delta=0.05)

    def test_shift_at_speed_matches_the_chain_of_point_masses(self):
        # Measured: full +0.694 Hz; chain +0.691 (40 segments), +0.694 (80), +0.802 (20).
        shift_full = self.full[150.0] - self.full[10.0]
        shift_chain = self.chain[150.0] - self.chain[10.0]
        self.assertGreater(shift_chain, 0.5)
        self.assertAlmostEqual(shift_full, shift_chain, delta=0.02)


if __name__ == "__main__":
    unittest.main()
