/* An FMI 2.0 FMU, model exchange and co-simulation, of a diagram printed
 * as C by mrdamper.engine.cprinter: model.c (generated) defines the
 * sizes, the start values and mr_rhs, mr_probe and mr_output over the
 * packed vector p; this file is the same for every diagram.
 *
 * Value references: 0 .. MR_NU-1 the inputs, then the MR_NY outputs, the
 * MR_NPAR parameters, the MR_NX states and their MR_NX derivatives.
 * Co-simulation integrates each communication step with the inputs held,
 * by Dormand-Prince 5(4) with error control at the experiment's
 * tolerance (1e-9 unless set), and locates every sign change of the
 * event indicators inside the step by bisection, so no step crosses a
 * velocity reversal or a switch. The inputs MR_EXTRAPOLATED marks (a
 * damper's motion: x, xdot, xddot, which move continuously) follow the
 * line through the host's last two values over the step instead of being
 * held (first-order extrapolation; a step's error then falls as its
 * square); the others (the current, which may jump) are held. */

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include "fmi2Functions.h"
#include "model.c"

#define MR_ARRAY(n) ((n) > 0 ? (n) : 1)
#define VR_INPUTS 0
#define VR_OUTPUTS (VR_INPUTS + MR_NU)
#define VR_PARAMS (VR_OUTPUTS + MR_NY)
#define VR_STATES (VR_PARAMS + MR_NPAR)
#define VR_DERIVATIVES (VR_STATES + MR_NX)
#define VR_END (VR_DERIVATIVES + MR_NX)

typedef struct {
    double t;
    double x[MR_ARRAY(MR_NX)];
    double p[MR_ARRAY(MR_NP)];
    double rtol;
    double u_host[MR_ARRAY(MR_NU)];     /* the inputs as the host set them */
    double u_prev[MR_ARRAY(MR_NU)];     /* ... at the last step's start */
    double slope[MR_ARRAY(MR_NU)];
    double t_prev, t_base;
    int have_prev;
    int model_exchange;
    fmi2CallbackFunctions cb;
    char name[128];
} Instance;

static void logged(Instance *m, fmi2Status status, const char *message) {
    if (m->cb.logger)
        m->cb.logger(m->cb.componentEnvironment, m->name, status,
                     status == fmi2OK ? "logAll" : "logStatusError", "%s",
                     message);
}

/* -- values ------------------------------------------------------------- */

static double value_of(Instance *m, fmi2ValueReference vr) {
    double y[MR_ARRAY(MR_NY)], dx[MR_ARRAY(MR_NX)];
    if (vr < VR_OUTPUTS) return m->u_host[vr - VR_INPUTS];
    if (vr < VR_PARAMS) {
        mr_output(m->t, m->x, m->p, y);
        return y[vr - VR_OUTPUTS];
    }
    if (vr < VR_STATES) return m->p[MR_PAR_SLOTS[MR_PAR_FIRST[vr - VR_PARAMS]]];
    if (vr < VR_DERIVATIVES) return m->x[vr - VR_STATES];
    mr_rhs(m->t, m->x, m->p, dx);
    return dx[vr - VR_DERIVATIVES];
}

static fmi2Status set_value(Instance *m, fmi2ValueReference vr, double v) {
    int k;
    if (vr < VR_OUTPUTS) {
        m->u_host[vr - VR_INPUTS] = v;
        m->p[MR_U_SLOT[vr - VR_INPUTS]] = v;
        return fmi2OK;
    }
    if (vr >= VR_PARAMS && vr < VR_STATES) {
        int j = vr - VR_PARAMS;
        for (k = MR_PAR_FIRST[j]; k < MR_PAR_FIRST[j + 1]; k++)
            m->p[MR_PAR_SLOTS[k]] = v;
        return fmi2OK;
    }
    if (vr >= VR_STATES && vr < VR_DERIVATIVES) {
        m->x[vr - VR_STATES] = v;
        return fmi2OK;
    }
    logged(m, fmi2Error, "fmi2SetReal: that value reference cannot be set");
    return fmi2Error;
}

/* -- co-simulation's integrator ----------------------------------------- */

/* The inputs at time t of the current step (extrapolated or held). */
static void inputs_at(Instance *m, double t) {
    int k;
    for (k = 0; k < MR_NU; k++)
        m->p[MR_U_SLOT[k]] = m->u_host[k] + m->slope[k] * (t - m->t_base);
}

static void rhs_at(Instance *m, double t, const double *x, double *dx) {
    inputs_at(m, t);
    mr_rhs(t, x, m->p, dx);
}

static void indicators(Instance *m, double t, const double *x, double *g) {
    int j;
    if (!m->model_exchange) inputs_at(m, t);
    mr_probe(t, x, m->p, g);
    for (j = 0; j < MR_NG; j++) g[j] -= MR_G_LEVEL[j];
}

/* One Dormand-Prince 5(4) step of size h from (t, x): the new state in
 * out, the error estimate's weighted RMS norm returned. */
static double dopri_step(Instance *m, double t, const double *x, double h,
                         double *out) {
    static const double c2 = 1.0 / 5, c3 = 3.0 / 10, c4 = 4.0 / 5,
        c5 = 8.0 / 9;
    static const double a21 = 1.0 / 5, a31 = 3.0 / 40, a32 = 9.0 / 40,
        a41 = 44.0 / 45, a42 = -56.0 / 15, a43 = 32.0 / 9,
        a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561,
        a54 = -212.0 / 729, a61 = 9017.0 / 3168, a62 = -355.0 / 33,
        a63 = 46732.0 / 5247, a64 = 49.0 / 176, a65 = -5103.0 / 18656,
        b1 = 35.0 / 384, b3 = 500.0 / 1113, b4 = 125.0 / 192,
        b5 = -2187.0 / 6784, b6 = 11.0 / 84,
        e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920,
        e5 = -17253.0 / 339200, e6 = 22.0 / 525, e7 = -1.0 / 40;
    double k1[MR_ARRAY(MR_NX)], k2[MR_ARRAY(MR_NX)], k3[MR_ARRAY(MR_NX)],
        k4[MR_ARRAY(MR_NX)], k5[MR_ARRAY(MR_NX)], k6[MR_ARRAY(MR_NX)],
        k7[MR_ARRAY(MR_NX)], s[MR_ARRAY(MR_NX)];
    double norm = 0.0;
    int i;
    rhs_at(m, t, x, k1);
    for (i = 0; i < MR_NX; i++) s[i] = x[i] + h * a21 * k1[i];
    rhs_at(m, t + c2 * h, s, k2);
    for (i = 0; i < MR_NX; i++) s[i] = x[i] + h * (a31 * k1[i] + a32 * k2[i]);
    rhs_at(m, t + c3 * h, s, k3);
    for (i = 0; i < MR_NX; i++)
        s[i] = x[i] + h * (a41 * k1[i] + a42 * k2[i] + a43 * k3[i]);
    rhs_at(m, t + c4 * h, s, k4);
    for (i = 0; i < MR_NX; i++)
        s[i] = x[i] + h * (a51 * k1[i] + a52 * k2[i] + a53 * k3[i]
                           + a54 * k4[i]);
    rhs_at(m, t + c5 * h, s, k5);
    for (i = 0; i < MR_NX; i++)
        s[i] = x[i] + h * (a61 * k1[i] + a62 * k2[i] + a63 * k3[i]
                           + a64 * k4[i] + a65 * k5[i]);
    rhs_at(m, t + h, s, k6);
    for (i = 0; i < MR_NX; i++)
        out[i] = x[i] + h * (b1 * k1[i] + b3 * k3[i] + b4 * k4[i]
                             + b5 * k5[i] + b6 * k6[i]);
    rhs_at(m, t + h, out, k7);
    for (i = 0; i < MR_NX; i++) {
        double err = h * (e1 * k1[i] + e3 * k3[i] + e4 * k4[i] + e5 * k5[i]
                          + e6 * k6[i] + e7 * k7[i]);
        double scale = 1e-3 * m->rtol + m->rtol * fmax(fabs(x[i]),
                                                        fabs(out[i]));
        norm += (err / scale) * (err / scale);
    }
    return MR_NX > 0 ? sqrt(norm / MR_NX) : 0.0;
}

static int sign_changed(const double *a, const double *b) {
    int j;
    for (j = 0; j < MR_NG; j++)
        if ((a[j] < 0.0 && b[j] > 0.0) || (a[j] > 0.0 && b[j] < 0.0))
            return 1;
    return 0;
}

/* Integrate from m->t to end, the inputs held. */
static fmi2Status integrate(Instance *m, double end) {
    double h = (end - m->t) / 8.0, next[MR_ARRAY(MR_NX)];
    double g0[MR_ARRAY(MR_NG)], g1[MR_ARRAY(MR_NG)];
    long steps = 0;
    int i;
    indicators(m, m->t, m->x, g0);
    while (m->t < end) {
        double norm;
        if (m->t + h > end) h = end - m->t;
        if (++steps > 10000000L || !(h > 1e-15 * fmax(1.0, fabs(m->t)))) {
            logged(m, fmi2Error, "fmi2DoStep: the integrator's step fell "
                                 "below its floor");
            return fmi2Error;
        }
        norm = dopri_step(m, m->t, m->x, h, next);
        if (!(norm <= 1.0)) {
            h *= fmax(0.2, 0.9 * pow(norm > 0 ? norm : 1e10, -0.2));
            continue;
        }
        indicators(m, m->t + h, next, g1);
        if (sign_changed(g0, g1)) {
            /* bisect the step to the first sign change, then step just
             * past it: each step integrates one smooth piece */
            double lo = 0.0, hi = h;
            while (hi - lo > 1e-13 * fmax(1.0, fabs(m->t))) {
                double mid = 0.5 * (lo + hi);
                dopri_step(m, m->t, m->x, mid, next);
                indicators(m, m->t + mid, next, g1);
                if (sign_changed(g0, g1)) hi = mid; else lo = mid;
            }
            dopri_step(m, m->t, m->x, hi, next);
            h = hi;
            indicators(m, m->t + h, next, g1);
        }
        for (i = 0; i < MR_NX; i++) m->x[i] = next[i];
        m->t += h;
        memcpy(g0, g1, sizeof g0);
        h *= fmin(5.0, 0.9 * pow(norm > 1e-10 ? norm : 1e-10, -0.2));
    }
    m->t = end;
    return fmi2OK;
}

/* -- the common interface ---------------------------------------------- */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n,
                               const fmi2String categories[]) {
    (void)c; (void)on; (void)n; (void)categories;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type,
                              fmi2String guid, fmi2String resources,
                              const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean logging) {
    Instance *m;
    (void)resources; (void)visible; (void)logging;
    if (!functions || !functions->allocateMemory || !functions->freeMemory)
        return NULL;
    if (guid && strcmp(guid, MR_GUID) != 0) {
        if (functions->logger)
            functions->logger(functions->componentEnvironment, name,
                              fmi2Error, "logStatusError",
                              "fmi2Instantiate: the GUID %s is not this "
                              "FMU's (%s)", guid, MR_GUID);
        return NULL;
    }
    m = (Instance *)functions->allocateMemory(1, sizeof(Instance));
    if (!m) return NULL;
    memset(m, 0, sizeof *m);
    m->cb = *functions;
    strncpy(m->name, name ? name : "mrdamper", sizeof m->name - 1);
    m->model_exchange = type == fmi2ModelExchange;
    memcpy(m->p, MR_P0, sizeof m->p);
    m->rtol = 1e-9;
    {
        int k;
        for (k = 0; k < MR_NU; k++) m->u_host[k] = m->p[MR_U_SLOT[k]];
    }
    return m;
}

void fmi2FreeInstance(fmi2Component c) {
    Instance *m = (Instance *)c;
    if (m) m->cb.freeMemory(m);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolerance_defined,
                               fmi2Real tolerance, fmi2Real start,
                               fmi2Boolean stop_defined, fmi2Real stop) {
    Instance *m = (Instance *)c;
    (void)stop_defined; (void)stop;
    if (tolerance_defined && tolerance > 0.0) m->rtol = fmin(tolerance, 1e-6);
    m->t = start;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }

fmi2Status fmi2Reset(fmi2Component c) {
    Instance *m = (Instance *)c;
    int k;
    memset(m->x, 0, sizeof m->x);
    memset(m->slope, 0, sizeof m->slope);
    m->have_prev = 0;
    for (k = 0; k < MR_NU; k++) m->u_host[k] = 0.0;
    memcpy(m->p, MR_P0, sizeof m->p);
    m->t = 0.0;
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[],
                       size_t n, fmi2Real value[]) {
    Instance *m = (Instance *)c;
    size_t k;
    for (k = 0; k < n; k++) {
        if (vr[k] >= VR_END) {
            logged(m, fmi2Error, "fmi2GetReal: no such value reference");
            return fmi2Error;
        }
        value[k] = value_of(m, vr[k]);
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[],
                       size_t n, const fmi2Real value[]) {
    Instance *m = (Instance *)c;
    size_t k;
    for (k = 0; k < n; k++) {
        if (vr[k] >= VR_END || set_value(m, vr[k], value[k]) != fmi2OK)
            return fmi2Error;
    }
    return fmi2OK;
}

#define MR_NO_VALUES(kind, type)                                            \
    fmi2Status fmi2Get##kind(fmi2Component c, const fmi2ValueReference vr[], \
                             size_t n, type value[]) {                      \
        (void)c; (void)vr; (void)value; return n ? fmi2Error : fmi2OK;     \
    }                                                                       \
    fmi2Status fmi2Set##kind(fmi2Component c, const fmi2ValueReference vr[], \
                             size_t n, const type value[]) {                \
        (void)c; (void)vr; (void)value; return n ? fmi2Error : fmi2OK;     \
    }
MR_NO_VALUES(Integer, fmi2Integer)
MR_NO_VALUES(Boolean, fmi2Boolean)
MR_NO_VALUES(String, fmi2String)

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state) {
    Instance *m = (Instance *)c;
    Instance *copy = (Instance *)(*state ? *state
                                  : m->cb.allocateMemory(1, sizeof(Instance)));
    if (!copy) return fmi2Error;
    *copy = *m;
    *state = copy;
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
    Instance *m = (Instance *)c;
    fmi2CallbackFunctions cb = m->cb;
    *m = *(Instance *)state;
    m->cb = cb;
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state) {
    Instance *m = (Instance *)c;
    if (*state) m->cb.freeMemory(*state);
    *state = NULL;
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state,
                                      size_t *size) {
    (void)c; (void)state;
    *size = sizeof(Instance);
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state,
                                 fmi2Byte bytes[], size_t size) {
    (void)c;
    if (size < sizeof(Instance)) return fmi2Error;
    memcpy(bytes, state, sizeof(Instance));
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[],
                                   size_t size, fmi2FMUstate *state) {
    Instance *m = (Instance *)c;
    if (size < sizeof(Instance)) return fmi2Error;
    if (!*state) *state = m->cb.allocateMemory(1, sizeof(Instance));
    if (!*state) return fmi2Error;
    memcpy(*state, bytes, sizeof(Instance));
    ((Instance *)*state)->cb = m->cb;
    return fmi2OK;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c,
        const fmi2ValueReference unknown[], size_t n_unknown,
        const fmi2ValueReference known[], size_t n_known,
        const fmi2Real dv_known[], fmi2Real dv_unknown[]) {
    (void)c; (void)unknown; (void)n_unknown; (void)known; (void)n_known;
    (void)dv_known; (void)dv_unknown;
    return fmi2Error;       /* providesDirectionalDerivative="false" */
}

/* -- model exchange ------------------------------------------------------ */

fmi2Status fmi2EnterEventMode(fmi2Component c) { (void)c; return fmi2OK; }

fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *info) {
    (void)c;
    info->newDiscreteStatesNeeded = fmi2False;
    info->terminateSimulation = fmi2False;
    info->nominalsOfContinuousStatesChanged = fmi2False;
    info->valuesOfContinuousStatesChanged = fmi2False;
    info->nextEventTimeDefined = fmi2False;
    info->nextEventTime = 0.0;
    return fmi2OK;
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) { (void)c; return fmi2OK; }

fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean no_set,
                                       fmi2Boolean *enter_event,
                                       fmi2Boolean *terminate) {
    (void)c; (void)no_set;
    *enter_event = fmi2False;
    *terminate = fmi2False;
    return fmi2OK;
}

fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time) {
    ((Instance *)c)->t = time;
    return fmi2OK;
}

fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[],
                                   size_t n) {
    Instance *m = (Instance *)c;
    if (n != MR_NX) return fmi2Error;
    memcpy(m->x, x, n * sizeof(double));
    return fmi2OK;
}

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dx[], size_t n) {
    Instance *m = (Instance *)c;
    if (n != MR_NX) return fmi2Error;
    if (n) mr_rhs(m->t, m->x, m->p, dx);
    return fmi2OK;
}

fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real g[], size_t n) {
    Instance *m = (Instance *)c;
    if (n != MR_NG) return fmi2Error;
    if (n) indicators(m, m->t, m->x, g);
    return fmi2OK;
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t n) {
    Instance *m = (Instance *)c;
    if (n != MR_NX) return fmi2Error;
    memcpy(x, m->x, n * sizeof(double));
    return fmi2OK;
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x[],
                                             size_t n) {
    size_t k;
    (void)c;
    for (k = 0; k < n; k++) x[k] = 1.0;
    return fmi2OK;
}

/* -- co-simulation ------------------------------------------------------- */

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c,
        const fmi2ValueReference vr[], size_t n, const fmi2Integer order[],
        const fmi2Real value[]) {
    (void)c; (void)vr; (void)order; (void)value;
    return n ? fmi2Error : fmi2OK;     /* canInterpolateInputs="false" */
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c,
        const fmi2ValueReference vr[], size_t n, const fmi2Integer order[],
        fmi2Real value[]) {
    (void)c; (void)vr; (void)order; (void)value;
    return n ? fmi2Error : fmi2OK;     /* maxOutputDerivativeOrder="0" */
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real now, fmi2Real size,
                      fmi2Boolean no_set_prior) {
    Instance *m = (Instance *)c;
    (void)no_set_prior;
    if (!(size > 0.0)) {
        logged(m, fmi2Error, "fmi2DoStep: the step size must be above 0");
        return fmi2Error;
    }
    fmi2Status status;
    int k;
    m->t = m->t_base = now;
    for (k = 0; k < MR_NU; k++) {
        m->slope[k] = (MR_EXTRAPOLATED[k] && m->have_prev && now > m->t_prev)
            ? (m->u_host[k] - m->u_prev[k]) / (now - m->t_prev) : 0.0;
        m->u_prev[k] = m->u_host[k];
    }
    m->t_prev = now;
    m->have_prev = 1;
    status = integrate(m, now + size);
    inputs_at(m, now + size);       /* the outputs at the step's end */
    return status;
}

fmi2Status fmi2CancelStep(fmi2Component c) { (void)c; return fmi2Error; }

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s,
                         fmi2Status *value) {
    (void)c; (void)s; *value = fmi2OK; return fmi2OK;
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s,
                             fmi2Real *value) {
    Instance *m = (Instance *)c;
    (void)s; *value = m->t; return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s,
                                fmi2Integer *value) {
    (void)c; (void)s; (void)value; return fmi2Discard;
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s,
                                fmi2Boolean *value) {
    (void)c; (void)s; *value = fmi2False; return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s,
                               fmi2String *value) {
    (void)c; (void)s; (void)value; return fmi2Discard;
}
