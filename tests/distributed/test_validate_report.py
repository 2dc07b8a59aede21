"""granular validate --only: the report says which cases it holds and how to run them again."""
import subprocess


def test_only_selection_is_named_in_the_report(granular, tmp_path):
    out = tmp_path / "v"
    cases = ["q_const093_phi200_T", "q_const093_phi200_Tz"]
    r = subprocess.run([granular, "validate", "--only", *cases, "--out", str(out), "--no-figures",
                        "--progress", "1000"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    report = (out / "report.md").read_text()
    assert report.startswith("# Validation report: selected cases\n"), report[:200]
    # The recorded command runs the same selection (no suite flag the user did not give).
    assert f"- command: `granular validate --only {' '.join(cases)} --out {out}`" in report
    # With a suite flag the title names the suite and the command keeps the flag.
    out2 = tmp_path / "q"
    r = subprocess.run([granular, "validate", "--quick", "--only", cases[0], "--out", str(out2),
                        "--no-figures", "--progress", "1000"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    report = (out2 / "report.md").read_text()
    assert report.startswith("# Validation report: quick suite\n"), report[:200]
    assert f"- command: `granular validate --quick --only {cases[0]} --out {out2}`" in report
