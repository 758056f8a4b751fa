"""The one printer of a schedule (:mod:`mrdamper.printing.schedule`), in
three dialects:

- :class:`Python`: plain Python, the blocks' python-control wrappers
  (:func:`mrdamper.blocks.leaf`) and the Python backend's vector program
  (:mod:`mrdamper.engine.boundsystem`);
- :class:`Numba`: the compiled backend's module
  (:mod:`mrdamper.engine.codegen`), Python with numba's decorator and
  ``objmode`` for a user's leaf run in Python;
- :class:`C`: C99 (:mod:`mrdamper.engine.cprinter`), which refuses what
  has no C form: a user's leaf, a constant that is not a number.

A dialect is told how to name a kernel (``kernel``: the function -> its
name in the printed text, or for C the printed kernel, with its ``name``
and ``width``); it prints every expression and statement the schedule
has, and each sum left to right in its terms' order, so the three compute
the same numbers.
"""

from mrdamper.printing import schedule as s


def c_number(value):
    """A C double literal that reads back as ``value`` exactly."""
    value = float(value)
    if value != value:
        return "NAN"
    if value in (float("inf"), float("-inf")):
        return "INFINITY" if value > 0 else "(-INFINITY)"
    text = repr(value)
    return text if any(c in text for c in ".en") else text + ".0"


class _Reads:
    """The reads every dialect prints alike: names, slots, signals and
    packed numbers (an integer through ``integer``, a format of the
    read)."""

    integer = "{}"

    def expression(self, e):
        method = getattr(self, "e_" + type(e).__name__, None)
        if method is None:
            raise self.unprintable(e)
        return method(e)

    def unprintable(self, e):
        return TypeError(f"a {type(e).__name__} has no "
                         f"{type(self).__name__} form")

    def e_Name(self, e):
        return e.name

    def e_Element(self, e):
        return f"{e.array}[{e.index}]"

    def e_Signal(self, e):
        return f"s{e.index}"

    def e_Packed(self, e):
        if e.kind == "bool":
            return f"(p[{e.offset}] != 0.0)"
        if e.kind == "int":
            return self.integer.format(f"p[{e.offset}]")
        return f"p[{e.offset}]"


class Python(_Reads):
    """Plain Python: functions of floats and float vectors."""

    indent = "    "
    integer = "np.int64({})"

    def __init__(self, kernel):
        self.kernel = kernel

    # -- expressions -------------------------------------------------------

    def e_PackedArray(self, e):
        d = e.descriptor
        read = f"p[int(p[{d}]):int(p[{d}]) + int(p[{d + 1}])]"
        if e.ndim > 1:
            shape = ", ".join(f"int(p[{d + 2 + k}])" for k in range(e.ndim))
            read += f".reshape(({shape}))"
        return read

    def e_Record(self, e):
        return f"{e.name}({', '.join(map(self.expression, e.items))})"

    def e_Items(self, e):
        return "(" + "".join(f"{self.expression(i)}, " for i in e.items) + ")"

    def e_Key(self, e):
        return f"{e.mapping}[{e.key!r}]"

    def e_Part(self, e):
        return f"{self.expression(e.of)}[{e.index}]"

    def e_Number(self, e):
        return repr(float(e.value))

    def e_Sum(self, e):
        terms = []
        for gain, term in e.terms:
            read = self.expression(term)
            terms.append(read if gain == 1.0 else f"-{read}" if gain == -1.0
                         else f"{gain!r} * {read}")
        if not terms:
            return "0.0"
        return terms[0] + "".join(f" - {t[1:]}" if t.startswith("-")
                                  else f" + {t}" for t in terms[1:])

    def e_Dot(self, e):
        return " + ".join(f"{self.expression(c)} * {self.expression(v)}"
                          for c, v in e.terms) or "0.0"

    def e_Call(self, e):
        return (f"{self.kernel(e.function)}"
                f"({', '.join(map(self.expression, e.args))})")

    def e_Listed(self, e):
        return f"[{self.expression(e.item)}]"

    def e_Whole(self, e):
        return f"{e.name}[...]"

    def e_Range(self, e):
        return f"{e.name}[{e.start}:{e.stop}]"

    def e_Indexed(self, e):
        return f"{e.name}[{e.index}]"

    def e_Product(self, e):
        return f"({e.matrix} @ {e.vector})"

    def e_Copy(self, e):
        return f"{self.expression(e.of)}.copy()"

    def e_VectorCall(self, e):
        return f"{e.name}({', '.join(map(self.expression, e.args))})"

    # -- statements --------------------------------------------------------
    def statement(self, statement):
        """The lines of one statement (unindented)."""
        return getattr(self, "s_" + type(statement).__name__)(statement)

    def s_Assign(self, a):
        line = (", ".join(map(self.expression, a.targets)) + " = "
                + self.expression(a.value))
        return [line + (f"  # {a.comment}" if a.comment else "")]

    def s_Unpack(self, u):
        return ["".join(f"{self.expression(n)}, " for n in u.targets)
                + f"= {u.source}.tolist()"]

    def s_Comment(self, c):
        return [f"# {c.text}"]

    def s_Given(self, g):
        return [f"if {g.argument} is not None: "
                f"{self.expression(g.target)} = {g.argument}"]

    def s_UserCall(self, c):
        k, result = c.leaf, f"r{c.leaf}"
        lines = [f"w{k} = np.empty({len(c.inputs)})"]
        lines += [f"w{k}[{j}] = {self.expression(e)}"
                  for j, e in enumerate(c.inputs)]
        view = f"x[{c.states.start}:{c.states.stop}]"
        if c.key is None:
            lines += self.python_call(result, f"PY[{c.name!r}](t, {view}, "
                                              f"w{k})")
        else:
            lines.append(f"{result} = {self.user_kernel(c.key)}(t, {view}, "
                         f"w{k}" + "".join(f", {self.expression(v)}"
                                           for v in c.params) + ")")
        lines += [f"{self.expression(target)} = {result}" if c.scalar else
                  f"{self.expression(target)} = {result}[{j}]"
                  for j, target in enumerate(c.targets)]
        return lines

    def python_call(self, result, call):
        """The lines calling a user's leaf run in Python."""
        return [f"{result} = {call}"]

    def user_kernel(self, key):
        """The name of a user's compiled function."""
        return f"_user_{key}"

    # -- functions ---------------------------------------------------------
    def body(self, statements):
        """The indented lines of ``statements``."""
        return [self.indent + line for statement in statements
                for line in self.statement(statement)]

    def function(self, f):
        """The lines of :class:`schedule.Function` ``f``."""
        returns = ("return" if f.returns is None else
                   f"return {self.expression(f.returns)}")
        return ([f"def {f.name}({', '.join(f.arguments)}):"]
                + self.body(f.statements) + [self.indent + returns])


class Numba(Python):
    """The compiled backend's Python: each function of a diagram compiled
    by numba (for ``SIGNATURE`` of the module, when first taken), a user's
    compiled function read from the registry (its line added to
    ``imports``), a user's leaf run in Python called in ``objmode``."""

    def __init__(self, kernel, imports):
        super().__init__(kernel)
        self.imports = imports

    def user_kernel(self, key):
        name = f"_user_{key}"
        line = f"{name} = registered({key!r})"
        if line not in self.imports:
            self.imports.append(line)
        return name

    def python_call(self, result, call):
        return [f"with numba.objmode({result}='float64[::1]'):",
                f"    {result} = {call}"]

    def function(self, f):
        # compiled for SIGNATURE when first taken
        # (mrdamper.engine.codegen.compiled_kernel), not on import: a ride
        # whose integrals ride along never calls its diagram's plain rhs
        return ["@numba.njit(cache=True)"] + super().function(f)

    @staticmethod
    def records(records):
        """The lines defining the records (named tuples, one class per
        process: :func:`mrdamper.engine.codegen.record_class`)."""
        return [f"{name} = record_class({type_name!r}, {tuple(fields)!r})"
                for name, (type_name, fields) in records.items()]


class C(_Reads):
    """C99: a function ``name(t, x, p, out)`` of the schedule as ``static
    void mr_<name>(double t, const double *x, const double *p, double
    *out)``; ``kernel(function)`` gives the printed kernel (its ``name``
    and ``width``); what has no C form raises ``refusal``."""

    integer = "(double)(long long)({})"

    def __init__(self, kernel, refusal):
        self.kernel, self.refusal = kernel, refusal
        self.where = None

    def refuse(self, what):
        where = f"{self.where}: " if self.where else ""
        return self.refusal(f"{where}{what}")

    # -- expressions -------------------------------------------------------
    def unprintable(self, e):
        return self.refuse(f"a {type(e).__name__} does not print as C")

    def not_a_number(self, e):
        raise self.refuse("the diagram holds a constant that is not a "
                          "number: only numbers print as C")

    e_PackedArray = e_Record = e_Items = not_a_number

    def e_Part(self, e):
        return f"{self.expression(e.of)}_{e.index}"

    def e_Number(self, e):
        return c_number(e.value)

    def e_Sum(self, e):
        text = None
        for gain, term in e.terms:
            read = self.expression(term)
            if text is None:
                text = (read if gain == 1.0 else f"(-{read})" if gain == -1.0
                        else f"({self.gain(gain)} * {read})")
            elif gain in (1.0, -1.0):
                text = f"({text} {'+' if gain > 0 else '-'} {read})"
            else:
                text = (f"({text} {'+' if gain > 0 else '-'} "
                        f"({c_number(abs(gain))} * {read}))")
        return text or "0.0"

    @staticmethod
    def gain(value):
        """A gain leading a sum, a negative one as ``(-g)``."""
        return c_number(value) if value >= 0 else f"(-{c_number(-value)})"

    def e_Dot(self, e):
        text = None
        for c, v in e.terms:
            term = f"({self.expression(c)} * {self.expression(v)})"
            text = term if text is None else f"({text} + {term})"
        return text or "0.0"

    def e_Call(self, e):
        kernel = self.kernel(e.function)
        if kernel.width != 1:
            raise self.refuse(f"{kernel.name} of {kernel.width} values "
                              f"inside an expression does not print as C")
        return f"{kernel.name}({', '.join(map(self.expression, e.args))})"

    # -- statements and functions ------------------------------------------
    def function(self, f):
        """The text of :class:`schedule.Function` ``f``."""
        declared, body = [], []
        self.where = None
        for statement in f.statements:
            if isinstance(statement, s.Comment):
                self.where = statement.text     # the leaf what follows is
                continue
            self.where = (getattr(statement, "comment", None)
                          or getattr(statement, "path", None) or self.where)
            if isinstance(statement, s.UserCall):
                raise self.refuse("a leaf that is not a block of "
                                  "mrdamper.blocks (it runs in Python, or "
                                  "as the user's compiled function) does "
                                  "not print as C")
            if not isinstance(statement, s.Assign):
                raise self.refuse(f"a {type(statement).__name__} does not "
                                  f"print as C")
            body.append(self.assign(statement, declared))
        self.where = None
        out = f.arguments[3]
        head = (f"static void mr_{f.name}(double t, const double *x, "
                f"const double *p, double *{out}) {{")
        names = list(dict.fromkeys(declared))
        return "\n".join([head, "    (void)t; (void)x; (void)p;",
                          *[f"    double {n} = 0.0;" for n in names], *body,
                          *[f"    (void){n};" for n in names], "}"])

    def assign(self, a, declared):
        """The line of one assignment; the locals it writes added to
        ``declared``."""
        value = a.value
        if isinstance(value, s.Call):
            kernel = self.kernel(value.function)
            if len(a.targets) > 1:
                names = [self.expression(t) for t in a.targets]
            elif kernel.width > 1:
                names = [f"{self.expression(a.targets[0])}_{j}"
                         for j in range(kernel.width)]
            else:
                names = [self.expression(a.targets[0])]
            if isinstance(a.targets[0], (s.Signal, s.Name)):   # not dx[i]
                declared += names
            args = [self.expression(e) for e in value.args]
            if kernel.width == 1:
                return f"    {names[0]} = {kernel.name}({', '.join(args)});"
            outs = ", ".join(f"&{n}" for n in names)
            return f"    {kernel.name}({', '.join(args + [outs])});"
        target = a.targets[0]
        if isinstance(target, (s.Signal, s.Name)):
            declared.append(self.expression(target))
        return f"    {self.expression(target)} = {self.expression(value)};"
