"""The README's results are the committed ones: each table the evaluate stage wrote to
reports/tables/ appears in the README word for word."""
import pytest


@pytest.mark.parametrize("name", ["table1", "table2", "table3"])
def test_readme_shows_the_committed_table(repo_root, name):
    table = (repo_root / "reports" / "tables" / f"{name}.md").read_text().strip()
    assert table in (repo_root / "README.md").read_text(), \
        f"README.md does not show reports/tables/{name}.md as committed"
