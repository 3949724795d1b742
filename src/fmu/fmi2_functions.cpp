// The FMI 2.0 functions a flexlink FMU exports (fmi2.hpp), each checking its instance and FMI's
// state machine before it calls the instance (fmu_instance.hpp). Nothing throws across the C
// interface: every exception becomes fmi2Error with its message logged.
#include <cctype>
#include <cstring>
#include <new>
#include <string>

#include "fmi2.hpp"
#include "fmu_instance.hpp"

#define FLEXLINK_FMI_EXPORT extern "C" __attribute__((visibility("default")))

using flexlink::fmu::Instance;
using flexlink::fmu::Phase;

namespace {

Instance* instance(fmi2Component c) { return static_cast<Instance*>(c); }

/// fmuResourceLocation as a path: "file:///p", "file://localhost/p" or "file:/p", %XX decoded.
bool resourcePath(const char* uri, std::string& path) {
  if (!uri) return false;
  std::string u = uri;
  if (u.rfind("file://localhost/", 0) == 0) {
    u = u.substr(16);
  } else if (u.rfind("file:///", 0) == 0) {
    u = u.substr(7);
  } else if (u.rfind("file:/", 0) == 0) {
    u = u.substr(5);
  } else {
    return false;
  }
  path.clear();
  for (std::size_t k = 0; k < u.size(); ++k) {
    if (u[k] == '%' && k + 2 < u.size() && std::isxdigit(static_cast<unsigned char>(u[k + 1])) &&
        std::isxdigit(static_cast<unsigned char>(u[k + 2]))) {
      path += static_cast<char>(std::stoi(u.substr(k + 1, 2), nullptr, 16));
      k += 2;
    } else {
      path += u[k];
    }
  }
  while (path.size() > 1 && path.back() == '/') path.pop_back();
  return true;
}

/// Runs `body` on a valid instance; exceptions become fmi2Error.
template <class Body>
fmi2Status guarded(fmi2Component c, const char* call, std::initializer_list<Phase> phases,
                   Body body) {
  Instance* i = instance(c);
  if (!i) return fmi2Error;
  if (!i->allowed(call, phases)) return fmi2Error;
  try {
    return body(*i);
  } catch (const std::bad_alloc&) {
    return i->fail(std::string(call) + ": out of memory");
  } catch (const std::exception& e) {
    return i->fail(std::string(call) + ": " + e.what());
  }
}

constexpr std::initializer_list<Phase> kAnyButError = {Phase::Instantiated, Phase::Initialization,
                                                       Phase::Event,        Phase::Continuous,
                                                       Phase::StepComplete, Phase::Terminated};

fmi2Status noVariables(fmi2Component c, const char* call, std::size_t nvr) {
  return guarded(c, call, kAnyButError, [&](Instance& i) {
    return nvr == 0 ? fmi2OK : i.fail(std::string(call) + ": the FMU has no such variables");
  });
}

fmi2Status unsupported(fmi2Component c, const char* call) {
  return guarded(c, call, kAnyButError, [&](Instance& i) {
    return i.fail(std::string(call) + ": not supported by this FMU (see modelDescription.xml)");
  });
}

}  // namespace

FLEXLINK_FMI_EXPORT const char* fmi2GetTypesPlatform() { return "default"; }
FLEXLINK_FMI_EXPORT const char* fmi2GetVersion() { return "2.0"; }

FLEXLINK_FMI_EXPORT fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType,
                                                  fmi2String fmuGUID,
                                                  fmi2String fmuResourceLocation,
                                                  const fmi2CallbackFunctions* functions,
                                                  fmi2Boolean /*visible*/, fmi2Boolean loggingOn) {
  const char* name = instanceName ? instanceName : "";
  const auto refuse = [&](const std::string& why) -> fmi2Component {
    if (functions && functions->logger)
      functions->logger(functions->componentEnvironment, name, fmi2Error, "logError", "%s",
                        why.c_str());
    return nullptr;
  };
  if (!functions || !functions->logger) return nullptr;  // (FMI 2.0: the logger is required)
  if (!instanceName || !*instanceName) return refuse("fmi2Instantiate: empty instanceName");
  if (fmuType != fmi2ModelExchange && fmuType != fmi2CoSimulation)
    return refuse("fmi2Instantiate: unknown fmuType");
  std::string resources;
  if (!resourcePath(fmuResourceLocation, resources))
    return refuse("fmi2Instantiate: fmuResourceLocation is not a file: URI");
  try {
    return new Instance(name, fmuType, fmuGUID ? fmuGUID : "", resources, functions,
                        loggingOn == fmi2True);
  } catch (const std::bad_alloc&) {
    return refuse("fmi2Instantiate: out of memory");
  } catch (const std::exception& e) {
    return refuse(std::string("fmi2Instantiate: ") + e.what());
  }
}

FLEXLINK_FMI_EXPORT void fmi2FreeInstance(fmi2Component c) { delete instance(c); }

FLEXLINK_FMI_EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn,
                                                   size_t /*nCategories*/,
                                                   const fmi2String /*categories*/[]) {
  return guarded(c, "fmi2SetDebugLogging", kAnyButError, [&](Instance& i) {
    i.logging = loggingOn == fmi2True;
    return fmi2OK;
  });
}

FLEXLINK_FMI_EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined,
                                                   fmi2Real tolerance, fmi2Real startTime,
                                                   fmi2Boolean /*stopTimeDefined*/,
                                                   fmi2Real /*stopTime*/) {
  return guarded(c, "fmi2SetupExperiment", {Phase::Instantiated}, [&](Instance& i) {
    // Co-Simulation: the tolerance is CVODE's relative tolerance (FMI 2.0, 4.2.1); Model
    // Exchange integrates outside the FMU
    if (toleranceDefined && i.type() == fmi2CoSimulation) {
      const fmi2Status status = i.setTolerance(tolerance);
      if (status != fmi2OK) return status;
    }
    return i.setTime(startTime);
  });
}

FLEXLINK_FMI_EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
  return guarded(c, "fmi2EnterInitializationMode", {Phase::Instantiated}, [&](Instance& i) {
    i.phase = Phase::Initialization;
    return fmi2OK;
  });
}

FLEXLINK_FMI_EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
  return guarded(c, "fmi2ExitInitializationMode", {Phase::Initialization}, [&](Instance& i) {
    i.phase = i.type() == fmi2ModelExchange ? Phase::Event : Phase::StepComplete;
    return fmi2OK;
  });
}

FLEXLINK_FMI_EXPORT fmi2Status fmi2Terminate(fmi2Component c) {
  return guarded(c, "fmi2Terminate", {Phase::Event, Phase::Continuous, Phase::StepComplete},
                 [&](Instance& i) {
                   i.phase = Phase::Terminated;
                   return fmi2OK;
                 });
}

FLEXLINK_FMI_EXPORT fmi2Status fmi2Reset(fmi2Component c) {
  Instance* i = instance(c);
  if (!i) return fmi2Error;
  i->reset();
  return fmi2OK;
}

FLEXLINK_FMI_EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[],
                                           size_t nvr, fmi2Real value[]) {
  return guarded(c, "fmi2GetReal", kAnyButError,
                 [&](Instance& i) { return i.getReal(vr, nvr, value); });
}
FLEXLINK_FMI_EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[],
                                              size_t nvr, fmi2Integer value[]) {
  return guarded(c, "fmi2GetInteger", kAnyButError,
                 [&](Instance& i) { return i.getInteger(vr, nvr, value); });
}
FLEXLINK_FMI_EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference*,
                                              size_t nvr, fmi2Boolean*) {
  return noVariables(c, "fmi2GetBoolean", nvr);
}
FLEXLINK_FMI_EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference*, size_t nvr,
                                             fmi2String*) {
  return noVariables(c, "fmi2GetString", nvr);
}

FLEXLINK_FMI_EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[],
                                           size_t nvr, const fmi2Real value[]) {
  return guarded(c, "fmi2SetReal", kAnyButError, [&](Instance& i) {
    if (i.phase == Phase::Terminated) return i.fail("fmi2SetReal: the instance is terminated");
    return i.setReal(vr, nvr, value);
  });
}
FLEXLINK_FMI_EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[],
                                              size_t nvr, const fmi2Integer value[]) {
  return guarded(c, "fmi2SetInteger", kAnyButError, [&](Instance& i) {
    if (i.phase == Phase::Terminated) return i.fail("fmi2SetInteger: the instance is terminated");
    return i.setInteger(vr, nvr, value);
  });
}
FLEXLINK_FMI_EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference*,
                                              size_t nvr, const fmi2Boolean*) {
  return noVariables(c, "fmi2SetBoolean", nvr);
}
FLEXLINK_FMI_EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference*, size_t nvr,
                                             const fmi2String*) {
  return noVariables(c, "fmi2SetString", nvr);
}

// No FMU state (canGetAndSetFMUstate="false").
FLEXLINK_FMI_EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate*) {
  return unsupported(c, "fmi2GetFMUstate");
}
FLEXLINK_FMI_EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate) {
  return unsupported(c, "fmi2SetFMUstate");
}
FLEXLINK_FMI_EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate*) {
  return unsupported(c, "fmi2FreeFMUstate");
}
FLEXLINK_FMI_EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate, size_t*) {
  return unsupported(c, "fmi2SerializedFMUstateSize");
}
FLEXLINK_FMI_EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate, fmi2Byte[],
                                                     size_t) {
  return unsupported(c, "fmi2SerializeFMUstate");
}
FLEXLINK_FMI_EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte[], size_t,
                                                       fmi2FMUstate*) {
  return unsupported(c, "fmi2DeSerializeFMUstate");
}

FLEXLINK_FMI_EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c,
                                                            const fmi2ValueReference vUnknown_ref[],
                                                            size_t nUnknown,
                                                            const fmi2ValueReference vKnown_ref[],
                                                            size_t nKnown, const fmi2Real dvKnown[],
                                                            fmi2Real dvUnknown[]) {
  return guarded(c, "fmi2GetDirectionalDerivative",
                 {Phase::Initialization, Phase::Event, Phase::Continuous, Phase::StepComplete,
                  Phase::Terminated},
                 [&](Instance& i) {
                   return i.directionalDerivative(vUnknown_ref, nUnknown, vKnown_ref, nKnown,
                                                  dvKnown, dvUnknown);
                 });
}

// Model Exchange.
FLEXLINK_FMI_EXPORT fmi2Status fmi2EnterEventMode(fmi2Component c) {
  return guarded(c, "fmi2EnterEventMode", {Phase::Event, Phase::Continuous}, [&](Instance& i) {
    i.phase = Phase::Event;
    return fmi2OK;
  });
}
FLEXLINK_FMI_EXPORT fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo* info) {
  return guarded(c, "fmi2NewDiscreteStates", {Phase::Event}, [&](Instance& i) {
    if (!info) return i.fail("fmi2NewDiscreteStates: null eventInfo");
    *info = fmi2EventInfo{fmi2False, fmi2False, fmi2False, fmi2False, fmi2False, 0.0};
    return fmi2OK;
  });
}
FLEXLINK_FMI_EXPORT fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) {
  return guarded(c, "fmi2EnterContinuousTimeMode", {Phase::Event}, [&](Instance& i) {
    i.phase = Phase::Continuous;
    return fmi2OK;
  });
}
FLEXLINK_FMI_EXPORT fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean,
                                                           fmi2Boolean* enterEventMode,
                                                           fmi2Boolean* terminateSimulation) {
  return guarded(c, "fmi2CompletedIntegratorStep", {Phase::Continuous}, [&](Instance& i) {
    if (!enterEventMode || !terminateSimulation)
      return i.fail("fmi2CompletedIntegratorStep: null argument");
    *enterEventMode = fmi2False;
    *terminateSimulation = fmi2False;
    return fmi2OK;
  });
}
FLEXLINK_FMI_EXPORT fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time) {
  return guarded(c, "fmi2SetTime", {Phase::Event, Phase::Continuous},
                 [&](Instance& i) { return i.setTime(time); });
}
FLEXLINK_FMI_EXPORT fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[],
                                                       size_t nx) {
  return guarded(c, "fmi2SetContinuousStates", {Phase::Event, Phase::Continuous},
                 [&](Instance& i) { return i.setStates(x, nx); });
}
FLEXLINK_FMI_EXPORT fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real derivatives[],
                                                  size_t nx) {
  return guarded(c, "fmi2GetDerivatives",
                 {Phase::Initialization, Phase::Event, Phase::Continuous, Phase::Terminated},
                 [&](Instance& i) { return i.getDerivatives(derivatives, nx); });
}
FLEXLINK_FMI_EXPORT fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real[], size_t ni) {
  return noVariables(c, "fmi2GetEventIndicators", ni);
}
FLEXLINK_FMI_EXPORT fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
  return guarded(c, "fmi2GetContinuousStates", kAnyButError,
                 [&](Instance& i) { return i.getStates(x, nx); });
}
FLEXLINK_FMI_EXPORT fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c,
                                                                 fmi2Real x_nominal[], size_t nx) {
  return guarded(c, "fmi2GetNominalsOfContinuousStates", kAnyButError, [&](Instance& i) {
    if (nx != i.states() || (nx > 0 && !x_nominal))
      return i.fail("fmi2GetNominalsOfContinuousStates: expected " + std::to_string(i.states()));
    for (size_t k = 0; k < nx; ++k) x_nominal[k] = 1.0;
    return fmi2OK;
  });
}

// Co-Simulation.
FLEXLINK_FMI_EXPORT fmi2Status fmi2SetRealInputDerivatives(fmi2Component c,
                                                           const fmi2ValueReference[], size_t,
                                                           const fmi2Integer[], const fmi2Real[]) {
  return unsupported(c, "fmi2SetRealInputDerivatives");
}
FLEXLINK_FMI_EXPORT fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c,
                                                            const fmi2ValueReference[], size_t,
                                                            const fmi2Integer[], fmi2Real[]) {
  return unsupported(c, "fmi2GetRealOutputDerivatives");
}
FLEXLINK_FMI_EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                                          fmi2Real communicationStepSize, fmi2Boolean) {
  return guarded(c, "fmi2DoStep", {Phase::StepComplete}, [&](Instance& i) {
    if (i.type() != fmi2CoSimulation)
      return i.fail("fmi2DoStep: the instance is a Model Exchange one");
    return i.doStep(currentCommunicationPoint, communicationStepSize);
  });
}
FLEXLINK_FMI_EXPORT fmi2Status fmi2CancelStep(fmi2Component c) {
  return unsupported(c, "fmi2CancelStep");
}
FLEXLINK_FMI_EXPORT fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind, fmi2Status*) {
  return unsupported(c, "fmi2GetStatus");
}
FLEXLINK_FMI_EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s,
                                                 fmi2Real* value) {
  return guarded(c, "fmi2GetRealStatus", kAnyButError, [&](Instance& i) {
    if (s != fmi2LastSuccessfulTime || !value)
      return i.fail("fmi2GetRealStatus: only fmi2LastSuccessfulTime");
    *value = i.time();
    return fmi2OK;
  });
}
FLEXLINK_FMI_EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind,
                                                    fmi2Integer*) {
  return unsupported(c, "fmi2GetIntegerStatus");
}
FLEXLINK_FMI_EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s,
                                                    fmi2Boolean* value) {
  return guarded(c, "fmi2GetBooleanStatus", kAnyButError, [&](Instance& i) {
    if (s != fmi2Terminated || !value) return i.fail("fmi2GetBooleanStatus: only fmi2Terminated");
    *value = fmi2False;
    return fmi2OK;
  });
}
FLEXLINK_FMI_EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind,
                                                   fmi2String*) {
  return unsupported(c, "fmi2GetStringStatus");
}
