"""Tables that fit the terminal: no cell is ever cut, no line is wider than the console.

``show_table`` chooses a layout by the console's width, first that fits:

1. the full table, ruled (rich's default box);
2. the same columns without rules (two spaces between columns);
3. fewer columns: the least important are left out first (``order``), never below ``required``,
   and a line names the columns left out;
4. one block per row: the row's most important cell as a heading, then ``label: value`` items,
   in ``order``, filled into lines.

A cell is wrapped only at spaces, and a cell of at most ``SHORT`` characters (a number with its unit,
a name, a range) never: a column is as wide as its longest unbreakable piece. Text from files goes
through ``printable``; cells are rich ``Text``, never parsed as markup.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Literal

from gaitc._record import record
from gaitc.cli.output import printable

if TYPE_CHECKING:
    from rich.console import Console

SHORT = 16  # a cell this short is never wrapped
GAP = 2  # spaces between the columns of an unruled table
INDENT = 2  # of a block's items
SEPARATOR = "   "  # between two items on a block's line

Cell = str | tuple[str, str]  # text, or (text, rich style)


@record
class Column:
    """One column: its heading, alignment and the label its value gets in the block layout."""

    head: str
    justify: Literal["left", "right"] = "left"
    label: str | None = None  # in a block (default: the heading); tells apart two columns both headed "limit"

    @property
    def block_label(self) -> str:
        return self.label if self.label is not None else self.head


def _cell_len(text: str) -> int:
    from rich.cells import cell_len

    return cell_len(text)


def _longest_word(text: str) -> int:
    return max((_cell_len(w) for w in text.split(" ")), default=0)


def _unbreakable(text: str) -> int:
    """The narrowest a cell may be drawn without cutting anything."""
    width = _cell_len(text)
    return width if width <= SHORT else _longest_word(text)


@record
class _Plain:
    heads: list[str]
    cells: list[list[tuple[str, str]]]  # per row, per column: (printable text, style)


def _normalise(columns: Sequence[Column], rows: Sequence[Sequence[Cell]]) -> _Plain:
    out = []
    for row in rows:
        if len(row) != len(columns):
            raise ValueError(f"a row has {len(row)} cells for {len(columns)} columns")
        out.append([(printable(c), "") if isinstance(c, str) else (printable(c[0]), c[1]) for c in row])
    return _Plain([printable(c.head) for c in columns], out)


def _widths(plain: _Plain, shown: Sequence[int], available: int) -> list[int] | None:
    """Content widths of the ``shown`` columns within ``available`` cells, or None if they cannot fit."""
    lows = [max([_longest_word(plain.heads[i])] + [_unbreakable(r[i][0]) for r in plain.cells]) for i in shown]
    highs = [max([_cell_len(plain.heads[i])] + [_cell_len(r[i][0]) for r in plain.cells]) for i in shown]
    highs = [max(lo, hi) for lo, hi in zip(lows, highs, strict=True)]
    if sum(highs) <= available:
        return highs
    slack = available - sum(lows)
    if slack < 0:
        return None
    widths = list(lows)
    for k in sorted(range(len(shown)), key=lambda k: highs[k] - lows[k]):  # whole cells for the short ones first
        extra = min(highs[k] - lows[k], slack)
        widths[k] += extra
        slack -= extra
    return widths


def _overhead(n: int, ruled: bool) -> int:
    """Width a table adds to its cells: rich's padding (1 each side) and rules, or GAP between columns."""
    return 3 * n + 1 if ruled else GAP * (n - 1)


def _table(title: str, columns: Sequence[Column], plain: _Plain, shown: Sequence[int], widths: list[int],
           ruled: bool):
    from rich import box
    from rich.table import Table
    from rich.text import Text

    table = Table(title=Text(title) if title else None, title_justify="left",
                  box=box.HEAVY_HEAD if ruled else None, pad_edge=ruled,
                  padding=(0, 1) if ruled else (0, GAP // 2),
                  header_style="bold" if ruled else "bold underline")
    for i, w in zip(shown, widths, strict=True):
        table.add_column(Text(plain.heads[i]), justify=columns[i].justify, width=w, overflow="fold")
    for row in plain.cells:
        table.add_row(*(Text(row[i][0], style=row[i][1]) for i in shown))
    return table


def _blocks(console: Console, title: str, columns: Sequence[Column], plain: _Plain, order: Sequence[int],
            heading: Sequence[int]) -> None:
    """One block per row: the ``heading`` cells as its first line, then the other cells as ``label: value``
    items, in ``order``, filled into lines."""
    from rich.text import Text

    room = console.width - INDENT
    if title:
        console.print(Text(title, style="italic"))
    for row in plain.cells:
        label = printable(columns[heading[0]].block_label)
        head = Text(f"{label} " if label else "", style="dim")
        for k, i in enumerate(heading):
            head.append((" " if k else "") + row[i][0], style=row[i][1] or "bold")
        console.print(head, overflow="fold")
        lines: list[Text] = []
        joinable = False  # may the next item go on the last line?
        for i in (i for i in order if i not in heading):
            column, (text, style) = columns[i], row[i]
            if not text:
                continue
            item = Text(f"{printable(column.block_label)}: ", style="dim")
            item.append(text, style=style)
            size = _cell_len(item.plain)
            if joinable and _cell_len(lines[-1].plain) + len(SEPARATOR) + size <= room:
                lines[-1].append(SEPARATOR)
                lines[-1].append_text(item)
            elif size <= room:
                lines.append(item)
                joinable = True
            else:  # longer than a line: wrapped at its spaces (a word longer than the line is folded)
                lines.extend(item.wrap(console, room, overflow="fold"))
                joinable = False
        for line in lines:
            console.print(Text(" " * INDENT) + line, overflow="fold")


def _listed(prefix: str, names: Sequence[str], width: int) -> list[str]:
    """``prefix`` and ``names`` joined by ", " in lines of ``width``, broken only between two names."""
    lines: list[str] = []
    line, fresh = prefix, True  # fresh: nothing on the line yet but the prefix or the indent
    for k, name in enumerate(names):
        piece = name + ("," if k < len(names) - 1 else "")
        if _cell_len(line) + (0 if fresh else 1) + _cell_len(piece) > width and line.strip():
            lines.append(line)
            line, fresh = " " * INDENT, True
        line += ("" if fresh else " ") + piece
        fresh = False
    lines.append(line)
    return lines


def show_table(console: Console, title: str, columns: Sequence[Column], rows: Sequence[Sequence[Cell]], *,
               order: Sequence[int] | None = None, required: int | None = None,
               heading: Sequence[int] | None = None) -> str:
    """Print the table in the first layout that fits ``console.width`` (module doc); the layout's name.

    order: column indices, the most important first (default: left to right); required: how many of
    ``order`` must be shown for the table form (default: all), else the rows become blocks;
    heading: the columns whose cells head a block (default: the first of ``order``).
    Returns ``"full"``, ``"unruled"``, ``"fewer"`` or ``"blocks"``.
    """
    from rich.text import Text

    plain = _normalise(columns, rows)
    title = printable(title)
    width = console.width
    everything = list(range(len(columns)))
    order = list(order) if order is not None else everything
    if sorted(order) != everything:
        raise ValueError("order must name every column once")
    required = len(order) if required is None else required
    for ruled in (True, False):
        widths = _widths(plain, everything, width - _overhead(len(everything), ruled))
        if widths is not None:
            console.print(_table(title, columns, plain, everything, widths, ruled))
            return "full" if ruled else "unruled"
    for keep in range(len(order) - 1, required - 1, -1):
        shown = sorted(order[:keep])
        widths = _widths(plain, shown, width - _overhead(len(shown), False))
        if widths is None:
            continue
        console.print(_table(title, columns, plain, shown, widths, False))
        left_out = [plain.heads[i] for i in everything if i not in shown]
        for line in _listed(f"not shown at {width} columns: ", left_out, width):
            console.print(Text(line, style="dim"), overflow="fold")
        return "fewer"
    _blocks(console, title, columns, plain, order, heading or order[:1])
    return "blocks"


def print_table(title: str, columns: Sequence[str], rows: Sequence[Sequence[object]]) -> None:
    """A table that fits the terminal (``show_table``); otherwise a '# title' line, a header line and
    tab-separated rows."""
    from gaitc.cli.output import is_terminal  # looked up at each call (the tests stand in a terminal)

    if is_terminal():
        from rich.console import Console

        show_table(Console(), title, [Column(str(c)) for c in columns], [[str(c) for c in row] for row in rows])
        return
    print(f"# {printable(title)}")
    print("\t".join(printable(c) for c in columns))
    for row in rows:
        print("\t".join(printable(c) for c in row))
