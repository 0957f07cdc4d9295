"""``python -m ballbalancer.case``: print the parameter table of the README (Markdown)."""

from ._sections import PARAMETERS

if __name__ == "__main__":
    print(PARAMETERS.markdown_table())
