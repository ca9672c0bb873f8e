"""`muybridge map` and `muybridge ge write|check` (the demo has its own test file)."""

from __future__ import annotations

import json

from muybridge import GRAMMAR_DIR
from muybridge.cli import main
from muybridge.ge import parse_grammar

LISTING_3_1 = str(GRAMMAR_DIR / "listing_3_1.bnf")


def run_json(capsys, *argv):
    code = main([*argv, "--json"])
    out = capsys.readouterr().out
    assert out.count("\n") == 1
    return code, json.loads(out)


def test_map_json_hand_traced_with_a_wrap(capsys):
    # Listing 3.1: <expr> 4 alternatives, <op> 4, <pre-op> 3, <var> 1 (no codon)
    # 4%4=0 <expr> <op> <expr> | 1%4=1 ( <expr> <op> <expr> ) | 3%4=3 <var>: X | 0%4=0 +
    # 2%4=2 <pre-op> ( <expr> ) | 3%3=0 Sin | 3%4=3 X   -> "( X + Sin ( X ) )", 7 codons read
    # wrap: 4%4=0 + | then codons 1..6 again give "( X + Sin ( X ) )": 14 reads, 1 wrap
    code, data = run_json(capsys, "map", LISTING_3_1, "--genome", "4,1,3,0,2,3,3")
    assert code == 0
    assert data == {"valid": True, "phenotype": "( X + Sin ( X ) ) + ( X + Sin ( X ) )",
                    "used_codons": 14, "wraps": 1, "depth": 5}
    code, data = run_json(capsys, "map", LISTING_3_1, "--genome", "4 1 3 0 2 3 3",
                          "--max-wraps", "0")
    # unfinished at the second <op>; the first half already reached <var> at level 5
    assert data == {"valid": False, "phenotype": None, "used_codons": 7, "wraps": 0,
                    "depth": 5}


def test_map_text(capsys):
    assert main(["map", LISTING_3_1, "--genome", "3"]) == 0
    out = capsys.readouterr().out
    assert "valid        yes" in out and "  X" in out and "used codons  1 of 1" in out


def test_map_errors_are_one_line_with_exit_2(capsys, tmp_path):
    assert main(["map", LISTING_3_1, "--genome", "1,-2"]) == 2
    assert capsys.readouterr().err.strip() == (
        "bad codon '-2' in --genome (a whole number 0 to 2147483646) (hint: codons are "
        "non-negative integers, e.g. --genome 12,7,255)")
    bad = tmp_path / "bad.bnf"
    bad.write_text("<a> ::= <b>\n<b> ::= x | <c>\n")
    assert main(["map", str(bad), "--genome", "1"]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"{bad}:2: undefined non-terminal <c>") and err.count("\n") == 1
    assert main(["map", str(GRAMMAR_DIR / "concatenating.bnf"), "--genome", "1"]) == 2
    assert "template" in capsys.readouterr().err


def test_ge_write_with_curves_file_values_and_frozen(capsys, tmp_path):
    curves = tmp_path / "seeds.json"
    curves.write_text(json.dumps([
        {"offset": 6.97, "terms": [[1, 7.7, -1.07], [2, 2.56, 2.97]]},
        "1.5+0.3*sin(1*2*PI*t+0.2)",
    ]))
    out = tmp_path / "g.bnf"
    code, data = run_json(capsys, "ge", "write", str(GRAMMAR_DIR / "concatenating.bnf"),
                          "--curves", str(curves), "--curve", "2", "--set", "low_amp_max=10",
                          "--frozen", "1", "-o", str(out))
    assert code == 0 and data["rules"] == 16 and data["start"] == "prog"
    g = parse_grammar(out.read_text())
    assert [p.text() for p in g.rules["curve0"].productions] == [
        "6.97+7.7*sin(1*2*PI*t+-1.07)+2.56*sin(2*2*PI*t+2.97)"]
    assert [p.text() for p in g.rules["curve2"].productions] == ["2"]
    assert len(g.rules["fcurve1"].productions) == 1 and len(g.rules["fcurve2"].productions) == 2
    assert len(g.rules["low_freq_amp_var"].productions) == 41


def test_ge_write_to_stdout_and_errors(capsys, tmp_path):
    assert main(["ge", "write", str(GRAMMAR_DIR / "free.bnf"), "--set", "joints=2"]) == 0
    text = capsys.readouterr().out
    assert parse_grammar(text).rules["prog"].productions[0].text() == "<fcurve>\n<fcurve>"
    assert main(["ge", "write", str(GRAMMAR_DIR / "concatenating.bnf")]) == 2
    err = capsys.readouterr().err
    assert "concatenating.bnf:13: the template loops over seed curves but none were given" in err
    bad = tmp_path / "c.json"
    bad.write_text("[1,\n 2")
    assert main(["ge", "write", str(GRAMMAR_DIR / "concatenating.bnf"), "--curves",
                 str(bad)]) == 2
    assert capsys.readouterr().err.startswith(f"{bad}:2: curves file is not JSON")


def test_ge_check(capsys):
    code, data = run_json(capsys, "ge", "check", LISTING_3_1)
    assert code == 0 and data["start"] == "expr" and data["min_depth"] == 2
    assert [(r["name"], r["alternatives"], r["min_depth"], r["max_depth"]) for r in
            data["rules"]] == [("expr", 4, 2, None), ("op", 4, 1, 1), ("pre-op", 3, 1, 1),
                               ("var", 1, 1, 1)]
