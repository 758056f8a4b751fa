"""The compiled integrator's methods as data: each Runge-Kutta or
Rosenbrock method its tableau (stages, weights, error estimate, dense
output), stepped by :mod:`mrdamper.engine.stepping` (one explicit
Runge-Kutta step for every explicit tableau, one Rosenbrock step for
every stiffly accurate Rosenbrock tableau, each with its step-size rule
apart) and driven by :mod:`mrdamper.engine.integrator`. The method codes
are what :data:`mrdamper.engine.integrator.METHODS` names; no other code
is built.

An explicit tableau (SciPy's ``RungeKutta`` classes' numbers, so a step
is SciPy's step): ``C`` the nodes, ``A`` the stage weights (row s for
stage s), ``B`` the solution's weights and ``E`` the error estimate's (one
row each, ``E`` over the stages and the FSAL stage f(t + h, y_new)),
``Q`` the dense output (row k: the stages' weights of s^(k+1)), its
``STAGES`` and its error estimator's order (the step-size rule's exponent
-1 / (order + 1) and the first step's order).
"""

import numpy as np

#: The method codes: Dormand-Prince 5(4) (SciPy's RK45), Bogacki-Shampine
#: 3(2) (SciPy's RK23) and Hairer and Wanner's Rodas4.
RK45, RK23, RODAS4 = 0, 1, 2
EPS = np.finfo(float).eps
#: The most stages an explicit tableau here has, plus its FSAL stage: the
#: rows of the integrator's stage array.
STAGE_ROWS = 7

# -- Dormand-Prince 5(4), SciPy's RK45 tableau (scipy/integrate/_ivp/rk.py) --
DP_C = np.array([0, 1/5, 3/10, 4/5, 8/9, 1])
DP_A = np.array([
    [0, 0, 0, 0, 0],
    [1/5, 0, 0, 0, 0],
    [3/40, 9/40, 0, 0, 0],
    [44/45, -56/15, 32/9, 0, 0],
    [19372/6561, -25360/2187, 64448/6561, -212/729, 0],
    [9017/3168, -355/33, 46732/5247, 49/176, -5103/18656]])
DP_B = np.array([35/384, 0, 500/1113, 125/192, -2187/6784, 11/84])
DP_E = np.array([-71/57600, 0, 71/16695, -71/1920, 17253/339200, -22/525,
                 1/40])
DP_P = np.array([
    [1, -8048581381/2820520608, 8663915743/2820520608,
     -12715105075/11282082432],
    [0, 0, 0, 0],
    [0, 131558114200/32700410799, -68118460800/10900136933,
     87487479700/32700410799],
    [0, -1754552775/470086768, 14199869525/1410260304,
     -10690763975/1880347072],
    [0, 127303824393/49829197408, -318862633887/49829197408,
     701980252875 / 199316789632],
    [0, -282668133/205662961, 2019193451/616988883, -1453857185/822651844],
    [0, 40617522/29380423, -110615467/29380423, 69997945/29380423]])
DP_Q = np.ascontiguousarray(DP_P.T)  # row k: the weights of s^(k+1)
DP_B_ROW = np.ascontiguousarray(DP_B.reshape(1, -1))
DP_E_ROW = np.ascontiguousarray(DP_E.reshape(1, -1))
DP_STAGES, DP_ERROR_ORDER = 6, 4

# -- Bogacki-Shampine 3(2), SciPy's RK23 tableau (scipy/integrate/_ivp/rk.py) -
BS_C = np.array([0, 1/2, 3/4])
BS_A = np.array([
    [0, 0, 0],
    [1/2, 0, 0],
    [0, 3/4, 0]])
BS_B_ROW = np.array([[2/9, 1/3, 4/9]])
BS_E_ROW = np.array([[5/72, -1/12, -1/9, 1/8]])
BS_Q = np.ascontiguousarray(np.array([
    [1, -4/3, 5/9],
    [0, 1, -2/3],
    [0, 4/3, -8/9],
    [0, -1, 1]]).T)
BS_STAGES, BS_ERROR_ORDER = 3, 2
SAFETY, MIN_FACTOR, MAX_FACTOR = 0.9, 0.2, 10.0

# -- Rodas4 (Hairer & Wanner, rodas.f ROCOE, METH=1) --------------------------
# Stage i solves (I/(h gamma) - J) k_i = f(t + c_i h, y + sum_j a_ij k_j)
#   + h d_i df/dt + sum_j (c_ij / h) k_j; row 6 of a is row 5 plus k_5, the
# embedded solution; y_new = that + k_6, and k_6 is the error estimate.
RO_GAMMA = 0.25
RO_T = np.array([0.0, 0.386, 0.21, 0.63, 1.0, 1.0])
RO_D = np.array([0.25, -0.1043, 0.1035, -0.0362, 0.0, 0.0])
RO_A = np.array([
    [0, 0, 0, 0, 0],
    [1.544, 0, 0, 0, 0],
    [0.9466785280815826, 0.2557011698983284, 0, 0, 0],
    [3.314825187068521, 2.896124015972201, 0.9986419139977817, 0, 0],
    [1.221224509226641, 6.019134481288629, 12.53708332932087,
     -0.6878860361058950, 0],
    [1.221224509226641, 6.019134481288629, 12.53708332932087,
     -0.6878860361058950, 1.0]])
RO_C = np.array([
    [0, 0, 0, 0, 0],
    [-5.6688, 0, 0, 0, 0],
    [-2.430093356833875, -0.2063599157091915, 0, 0, 0],
    [-0.1073529058151375, -9.594562251023355, -20.47028614809616, 0, 0],
    [7.496443313967647, -10.24680431464352, -33.99990352819905,
     11.70890893206160, 0],
    [8.083246795921522, -7.981132988064893, -31.52159432874371,
     16.31930543123136, -6.058818238834054]])
# dense output: y(s) = (1-s) y0 + s (y1 + (1-s) (d2 + s d3)), d = RO_H @ k
RO_H = np.array([
    [10.12623508344586, -7.487995877610167, -34.80091861555747,
     -7.992771707568823, 1.025137723295662],
    [-0.6762803392801253, 6.087714651680015, 16.43084320892478,
     24.76722511418386, -6.594389125716872]])
RO_FAC_MIN, RO_FAC_MAX = 1 / 6, 5.0   # h_new / h between 0.2 and 6
RO_ERROR_ORDER = 3                     # its first step's order
