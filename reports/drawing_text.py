"""What the Chapter 3 drawings share: the font and colours, a block's
builder, equation and parameters from its description
(:class:`blocks.Block`), and equation lines escaped and wrapped for
Graphviz's HTML-like labels."""

from mrdamper.blocks import block_of

FONT = "DejaVu Sans"


#: Longest equation line (characters) in a complete diagram's drawing
#: (``WRAP``) and in a subsystem's (``WRAP_DETAIL``); a longer one is broken
#: at a space, so that the drawing, printed across a landscape page, keeps
#: its text at 8 pt or more.
WRAP, WRAP_DETAIL = 18, 48

#: Colours: a block, a neighbour block (dashed), a port.
INK, GREY, PORT_FILL = "#1f3b5b", "#888888", "#dfe7ef"


def _words(text):
    """``text`` split at the spaces outside parentheses."""
    words, depth, current = [], 0, ""
    for char in text:
        depth += {"(": 1, ")": -1}.get(char, 0)
        if char == " " and depth == 0:
            words.append(current)
            current = ""
        else:
            current += char
    return words + [current]


def wrapped(line, width):
    """``line`` broken at spaces, outside parentheses where it can be, into
    pieces of at most ``width`` characters (a piece without a space may be
    longer); the continuations indented."""
    if len(line) <= width:
        return [line]
    words = []
    for word in _words(line):
        words += word.split(" ") if len(word) > width else [word]
    pieces, current = [], ""
    for word in words:
        candidate = f"{current} {word}" if current else word
        if len(candidate) > width and current.strip():
            pieces.append(current.rstrip())
            current = "    " + word
        else:
            current = candidate
    pieces.append(current.rstrip())
    return pieces


def builder_of(system):
    """Dotted name of the function that built a leaf block; ``None`` for a
    diagram."""
    block = block_of(system)
    return block.builder if block is not None else None


def block_equation(system):
    """The block's equation lines, with its own signal and parameter
    names (empty for a diagram)."""
    block = block_of(system)
    return list(block.equation) if block is not None else []


def block_parameters(system, params):
    """The parameters the block's equation takes, with their values in
    ``params`` (Table 3.1, the excitation, the gains)."""
    block = block_of(system)
    names = block.params if block is not None else ()
    return {k: params[k] for k in names if k in params}


def escaped(text):
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def reaches(after, start, goal):
    """Whether ``goal`` is reached from ``start`` along ``after`` (node ->
    the nodes it leads to): a wire that closes a loop."""
    seen, todo = set(), [start]
    while todo:
        node = todo.pop()
        if node == goal:
            return True
        if node not in seen:
            seen.add(node)
            todo += after.get(node, ())
    return False
