"""The loops of a directed graph (Tarjan's strongly connected
components): a diagram's algebraic loops (:mod:`mrdamper.engine.fastpath`)
and the project's import cycles (tests/test_structure.py).
"""


def cycles(nodes, needs):
    """The strongly connected components of ``needs`` that are loops
    (more than one node, or a node that needs itself), in ``nodes`` order.
    Tarjan's algorithm."""
    index, low, on_stack, stack, result = {}, {}, set(), [], []
    counter = [0]

    def connect(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on_stack.add(v)
        for w in needs[v]:
            if w not in index:
                connect(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1 or v in needs[v]:
                result.append(sorted(component))
    for v in nodes:
        if v not in index:
            connect(v)
    return sorted(result)
