"""tests/tools/before_after.py: the re-made reproduction against the one before, side by side."""

from tests.tools.before_after import main

HEAD1 = "rho,quantity,ours,error,paper,deviation,relative_deviation,n_sigma,flag\n"
HEAD2 = "quantity,ours,error,paper,deviation,relative_deviation,n_sigma,flag\n"


def _tables(folder, phi_c, mu):
    folder.mkdir()
    (folder / "table1.csv").write_text(HEAD1 + f"1.4,phi_c,{phi_c},0.0001,0.847454,0,0,0,False\n")
    (folder / "table2.csv").write_text(HEAD2 + f"mu,{mu},0.02,1.006,0,0,0,False\n")
    return folder


def test_each_row_sets_before_after_and_their_difference_beside_the_papers(tmp_path):
    before = _tables(tmp_path / "before", 0.8435, 0.738)
    after = _tables(tmp_path / "after", 0.8431, 0.999)
    out = tmp_path / "ba.md"
    assert main(["--before", str(before), "--after", str(after), "--out", str(out)]) == 0
    text = out.read_text()
    # 0.8431 - 0.8435 = -0.0004, the paper's row of rho = 1.4
    assert "| 1.4 | 0.84350 ± 0.00010 | 0.84310 ± 0.00010 | -0.00040 | 0.84745 |" in text
    assert "| mu | 0.738 ± 0.020 | 0.999 ± 0.020 | 1.006 |" in text
