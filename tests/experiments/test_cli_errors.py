"""Bad input to the experiment commands ends in a clear error, never a traceback."""

import pytest
from click.testing import CliRunner

from sslcombo.cli import main


@pytest.mark.parametrize("args,needle", [
    (["run", "no-such-file.toml"], "does not exist"),
    (["run", "{bad}", "--trials", "1"], "not valid TOML"),
    (["run", "{unknown}"], "unknown keys"),
    (["run", "{overlap}"], "overlap"),
    (["run", "{dir}"], "not a file"),
    (["run", "experiment-1", "--trials", "0"], "0 is not in the range"),
    (["run", "experiment-1", "--workers", "0"], "0 is not in the range"),
    (["run", "experiment-1", "--backend", "mpi"], "'mpi' is not one of"),
    (["run", "experiment-1", "--seed", "-3"], "-3 is not in the range"),
    (["run", "experiment-1", "--scheduler", "tcp://127.0.0.1:1"], "needs --backend dask"),
    (["reproduce", "--trials", "x"], "is not a valid integer"),
    (["reproduce", "--ai", "paper-2007"], "unknown ai 'paper-2007'"),
    (["run", "experiment-1", "--ai", "paper-2006+wings"], "unknown improvement 'wings'"),
    (["run", "experiment-1", "--vision", "ssl-1999"], "'ssl-1999' is not one of"),
    (["run", "{badai}"], "unknown ai 'nobody'"),
    (["study", "angle", "--workers", "-1"], "not in the range"),
])
def test_bad_input(tmp_path, args, needle):
    files = {"bad": "x = [", "unknown": "colour = 'red'\n",
             "overlap": "[robots]\nA={x=0,y=0}\nB={x=0.05,y=0}\nC={x=1,y=1}\n[speeds]\npass=2\nredirect=2\nshot=3\n",
             "badai": "ai = 'nobody'\n[robots]\nA={x=0,y=0}\nB={x=1,y=0}\nC={x=1,y=1}\n[speeds]\npass=2\nredirect=2\nshot=3\n"}
    subs = {}
    for k, text in files.items():
        p = tmp_path / f"{k}.toml"
        p.write_text(text)
        subs[k] = str(p)
    subs["dir"] = str(tmp_path)
    args = [a.format(**subs) if a.startswith("{") else a for a in args]
    res = CliRunner().invoke(main, args)
    assert res.exit_code != 0
    assert needle in res.output
    assert "Traceback" not in res.output
    assert res.exception is None or isinstance(res.exception, SystemExit)
