#!/usr/bin/env python3
"""vine_tools reads a Vine log as a user would: typed messages and pandas tables per channel
equal to what the C++ decoder (`vine plot LOG --csv CHANNEL`) makes of the same log, the
documented example draws its plot, and bad logs (truncated, a foreign message) are counted,
not raised. Usage: log_test.py BUILD SOURCE"""
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import lcm
import numpy as np
import pandas as pd

BUILD, SOURCE = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from log_counts import lcm_counts  # noqa: E402
os.environ["VINE_LCM_PYTHON_PATH"] = os.path.join(BUILD, "lcmtypes", "python")
from vine_tools import Log, message_types  # noqa: E402

LOG = os.path.join(SOURCE, "data", "logs", "fig19_grow_to_light.lcmlog")
VINE = os.path.join(BUILD, "bin", "vine")


class LogTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.log = Log(LOG)

    def test_every_type_of_lcmtypes_is_known(self):
        files = [f for f in os.listdir(os.path.join(SOURCE, "lcmtypes")) if f.endswith(".lcm")]
        self.assertEqual(len(message_types()), len(files))

    def test_channel_counts_equal_lcm_eventlog(self):
        log = self.log
        self.assertEqual(log.channels(), lcm_counts(LOG))
        self.assertEqual(sum(log.dropped.values()), 0)
        self.assertIsNone(log.defect)

    def test_tables_equal_the_cpp_decoder_on_every_channel(self):
        log = self.log
        with tempfile.TemporaryDirectory() as tmp:
            for channel in log.channels():
                csv = os.path.join(tmp, channel + ".csv")
                subprocess.run([VINE, "plot", LOG, "--csv", channel, "--output", csv], check=True,
                               capture_output=True)
                expected = pd.read_csv(csv)
                table = log.table(channel)
                self.assertEqual(len(table), len(expected), channel)
                for column in expected.columns:
                    if pd.api.types.is_numeric_dtype(table[column]):
                        got = table[column].astype(float).to_numpy()
                        want = expected[column].astype(float).to_numpy()
                    else:   # strings (jacobian_calibration_t.status, servo_status_t.calibration_status);
                        # the CSV reader makes an empty string NaN
                        got = table[column].astype(str).tolist()
                        want = expected[column].fillna("").astype(str).tolist()
                    np.testing.assert_array_equal(got, want, err_msg=f"{channel}.{column}")

    def test_time_column_starts_at_the_first_event(self):
        log = self.log
        status = log.table("VINE_SERVO_STATUS")
        self.assertGreaterEqual(status.t_s.min(), 0.0)
        self.assertTrue((np.diff(status.log_utime) >= 0).all())

    def test_documented_example_draws_the_angular_error(self):
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "angular_error.png")
            subprocess.run([sys.executable, os.path.join(SOURCE, "python", "examples", "angular_error.py"), LOG, out],
                           check=True, timeout=120)
            with open(out, "rb") as f:
                self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n")
            self.assertGreater(os.path.getsize(out), 10000)

    def test_truncated_log_ends_at_its_last_whole_event(self):
        with tempfile.TemporaryDirectory() as tmp:
            cut = os.path.join(tmp, "cut.lcmlog")
            with open(LOG, "rb") as f:
                data = f.read()
            with open(cut, "wb") as f:
                f.write(data[: len(data) // 2 + 7])
            log = Log(cut)
            total = sum(log.channels().values())
            self.assertGreater(total, 0)
            self.assertLess(total, sum(lcm_counts(LOG).values()))
            self.assertIn("truncated after", log.defect)
            log.table("VINE_SERVO_STATUS")

    def test_foreign_and_malformed_messages_are_counted_not_raised(self):
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "bad.lcmlog")
            shutil.copy(LOG, tmp)
            out = lcm.EventLog(path, "w", overwrite=True)
            good = next(e for e in lcm.EventLog(LOG, "r") if e.channel == "VINE_SERVO_STATUS")
            out.write_event(good.timestamp, "VINE_SERVO_STATUS", good.data)
            out.write_event(good.timestamp + 1, "VINE_SERVO_STATUS", good.data[:20])   # cut short
            out.write_event(good.timestamp + 2, "OTHER", b"\x01" * 16)                 # not a Vine type
            out.close()
            log = Log(path)
            self.assertEqual(log.channels(), {"VINE_SERVO_STATUS": 1})
            self.assertEqual(dict(log.dropped), {"VINE_SERVO_STATUS": 1, "OTHER": 1})


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
