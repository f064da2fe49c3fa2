"""User-facing errors: how a diagnostic quotes its line, and reading user files."""
import pytest

from bebop_dsl.errors import BebopError, Diagnostic, read_text


def test_the_caret_lines_up_under_a_tab_indented_line():
    source = "domain d\n\tcheck\tbad(x)\n"
    rendered = Diagnostic("d.bdl", 2, 8, "unknown condition `bad`").render(source)
    quoted, caret = rendered.splitlines()[1:]
    assert quoted == "        check   bad(x)"  # tabs shown as spaces (tab stops of 4)
    assert caret.index("^") == quoted.index("bad")


def test_a_byte_order_mark_is_not_part_of_the_text(tmp_path):
    path = tmp_path / "t.goal"
    path.write_bytes(b"\xef\xbb\xbftask t\n")
    assert read_text(str(path)) == "task t\n"


def test_text_that_is_not_utf8_is_reported_at_its_line_and_column(tmp_path):
    path = tmp_path / "t.goal"
    path.write_bytes(b"task t\n# caf\xe9\n")
    with pytest.raises(BebopError) as err:
        read_text(str(path))
    assert err.value.render().startswith(f"{path}:2:6: error: not UTF-8 text")
