"""A schedule: functions of straight-line statements on numbers, with
nothing in it that belongs to one printer.

A function (:class:`Function`) has a name, its arguments and statements.
An expression reads the time or a local (:class:`Name`), an entry of an
argument vector (:class:`Element`: ``x[i]``, the packed ``p[o]``, the
results ``dx[i]``, ``g[j]``, ``y[j]``), a signal of the diagram
(:class:`Signal`), a packed number read as a float, an integer or a flag
(:class:`Packed`), a packed array, record or tuple of such
(:class:`PackedArray`, :class:`Record`, :class:`Items`), a parameter by
name (:class:`Key`), one value of a tuple a call returned
(:class:`Part`), a number (:class:`Number`), a sum of signals with
constant gains in a fixed order (:class:`Sum`), a sum of products
(:class:`Dot`), or a call of a block's kernel (:class:`Call`). A
statement assigns (:class:`Assign`: one value, or the several a kernel
returns, to targets), unpacks a vector into locals (:class:`Unpack`),
comments (:class:`Comment`), or calls a user's leaf through its own
function (:class:`UserCall`), which only a Python printer can print. A
:class:`Schedule` holds the functions and what the records are.

The order of every floating-point operation is the schedule's: a sum is
printed left to right in its terms' order, so every printer computes the
same numbers.
"""

from dataclasses import dataclass, field


# -- expressions -------------------------------------------------------------

@dataclass(frozen=True)
class Name:
    """A local, an argument or a name of the printed module (``t``)."""
    name: str


@dataclass(frozen=True)
class Element:
    """Entry ``index`` of the argument vector ``array`` (``x``, ``dx``,
    ``g``, ``y``)."""
    array: str
    index: int


@dataclass(frozen=True)
class Signal:
    """Signal ``index`` of the diagram, a local of the function."""
    index: int


@dataclass(frozen=True)
class Packed:
    """The number at ``offset`` of the packed vector ``p``, read as
    ``kind``: ``"float"``, ``"int"`` or ``"bool"``."""
    offset: int
    kind: str = "float"


@dataclass(frozen=True)
class PackedArray:
    """An array of ``ndim`` dimensions packed in ``p``, read through its
    descriptor at ``descriptor``: p[descriptor] its start, then its size,
    then its shape (so the code reading it is the same whatever its
    length)."""
    descriptor: int
    ndim: int


@dataclass(frozen=True)
class Record:
    """A record (a named tuple ``name``) of packed values ``items``."""
    name: str
    items: tuple


@dataclass(frozen=True)
class Items:
    """A tuple of packed values."""
    items: tuple


@dataclass(frozen=True)
class Key:
    """Parameter ``key`` of the mapping argument ``mapping``."""
    mapping: str
    key: str


@dataclass(frozen=True)
class Part:
    """Value ``index`` of the tuple the local ``of`` holds."""
    of: Name
    index: int


@dataclass(frozen=True)
class Number:
    """A constant."""
    value: float


@dataclass(frozen=True)
class Sum:
    """sum of gain * expression over ``terms`` ((gain, expression) each,
    gains numbers), left to right; 0 without terms."""
    terms: tuple


@dataclass(frozen=True)
class Dot:
    """sum of coefficient * expression over ``terms`` ((coefficient,
    expression), both expressions), left to right; 0 without terms."""
    terms: tuple


@dataclass(frozen=True)
class Call:
    """A block's kernel ``function`` (a plain Python function of numbers)
    called with ``args``; it returns ``width`` numbers."""
    function: object
    args: tuple
    width: int = 1


@dataclass(frozen=True)
class Listed:
    """A one-element list of ``item`` (python-control's output of one
    value)."""
    item: object


# -- statements --------------------------------------------------------------

@dataclass(frozen=True)
class Assign:
    """``targets`` (one, or one per value a kernel returns) take
    ``value``; ``comment`` names the leaf."""
    targets: tuple
    value: object
    comment: str = None


@dataclass(frozen=True)
class Unpack:
    """The locals ``targets`` take the values of the vector argument
    ``source``, in order."""
    targets: tuple
    source: str


@dataclass(frozen=True)
class Comment:
    """A line naming what follows."""
    text: str


@dataclass(frozen=True)
class UserCall:
    """A user's leaf called through its own function: ``kind``
    (``"update"`` or ``"output"``) of leaf ``leaf`` at ``path``, given the
    time, its states ``x[states]``, a vector of ``inputs`` (expressions)
    and, compiled, the packed ``params``; the values go to ``targets``.
    ``key`` names the compiled function (None: it runs in Python, called
    by ``name``); ``scalar``, whether it returns one number."""
    leaf: int
    path: str
    kind: str
    states: slice
    inputs: tuple
    targets: tuple
    key: str = None
    name: str = None
    params: tuple = ()
    scalar: bool = False


# -- vectors: the Python backend's program (only Python prints them) -------

@dataclass(frozen=True)
class Whole:
    """The whole of the vector ``name``, written in place."""
    name: str


@dataclass(frozen=True)
class Range:
    """Entries ``start`` to ``stop`` of the vector ``name``."""
    name: str
    start: int
    stop: int


@dataclass(frozen=True)
class Indexed:
    """The entries of the vector ``name`` at the index vector ``index``."""
    name: str
    index: str


@dataclass(frozen=True)
class Product:
    """The matrix ``matrix`` times the vector ``vector`` (both names)."""
    matrix: str
    vector: str


@dataclass(frozen=True)
class Copy:
    """A copy of the vector ``of``."""
    of: object


@dataclass(frozen=True)
class VectorCall:
    """The function ``name`` of the printed module (a leaf's
    python-control function, or numpy's) called with ``args``."""
    name: str
    args: tuple


@dataclass(frozen=True)
class Given:
    """``target`` takes the optional argument ``argument`` where it is
    given (not None)."""
    argument: str
    target: object


# -- functions ---------------------------------------------------------------

@dataclass(frozen=True)
class Function:
    """A function: ``name(arguments)``, its ``statements``, and what it
    returns (an expression, or None: it writes its result argument)."""
    name: str
    arguments: tuple
    statements: tuple
    returns: object = None


@dataclass(frozen=True)
class Schedule:
    """A diagram's functions (``rhs``, ``probe``, ``output``, each of
    ``(t, x, p, out)``), and its records: generated name -> (type name,
    field names)."""
    functions: tuple
    records: dict = field(default_factory=dict)

    def function(self, name):
        """The function called ``name``."""
        return next(f for f in self.functions if f.name == name)
