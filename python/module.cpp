// The Python module focus._focus: focustool's commands as functions. Each call runs the command itself (the same
// modifier parsing, the same library call) on a private Session whose stack holds the caller's image, so a
// function and its command line give the same bytes, and the keywords are the command's modifiers
// (docs/commands.md). Images are OpenImageIO's Python ImageBuf, which wraps the C++ OIIO::ImageBuf: pybind11
// shares the class between OpenImageIO's module and this one when both were built with the same pybind11 ABI.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "focus/cli/command.h"
#include "focus/units.h"
#include "focus/cli/run.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/strutil.h>

#include <algorithm>
#include <cstdint>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace py = pybind11;

namespace {

/// Keywords every call takes besides its command's modifiers, applied to its Session.
struct SessionKeywords {
    int threads = 0;              ///< threads= (0: all cores)
    std::string colorConfig;      ///< colorconfig=: an OCIO config file ($OCIO, else the shipped one)
    uint64_t maxMemory_bytes = 0; ///< maxmem=: what reading an input may take (0: half the physical memory)
};

/// A modifier's text for a keyword's value: numbers as Python prints them (the shortest text that reads back
/// the same double), booleans 1 or 0, a list or tuple comma-separated (wavelengths=[610, 550, 465]).
std::string modifierText(const std::string& key, py::handle value)
{
    std::string text;
    if (py::isinstance<py::bool_>(value))
        text = value.cast<bool>() ? "1" : "0";
    else if (py::isinstance<py::str>(value))
        text = value.cast<std::string>();
    else if (py::isinstance<py::int_>(value) || py::isinstance<py::float_>(value))
        text = py::str(value).cast<std::string>();
    else if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value)) {
        std::vector<std::string> items;
        for (py::handle item : value)
            items.push_back(modifierText(key, item));
        text = OIIO::Strutil::join(items, ",");
    } else if (py::hasattr(value, "__float__"))  // NumPy's scalars
        text = py::str(py::float_(py::reinterpret_borrow<py::object>(value))).cast<std::string>();
    else
        throw py::type_error(key + "=" + py::repr(value).cast<std::string>()
                             + ": not a number, a string, a boolean or a list of them");
    if (text.find(':') != std::string::npos)
        throw py::value_error(key + "=" + text + ": a value cannot hold ':', which separates modifiers");
    return text;
}

const focus::Command& builtIn(const std::string& name)
{
    const focus::Command* command = focus::CommandRegistry::global().find(name);
    if (!command)
        throw std::logic_error("focus: the command " + name + " is not built in");
    return *command;
}

/// The keywords each kind of call takes besides its command's modifiers.
const std::vector<std::string> kSessionKeywords = {"threads", "colorconfig", "maxmem"};
const std::vector<std::string> kImageKeywords = {"threads", "colorconfig", "maxmem", "channels"};

/// "--defocus:psf=blades:blades=6" for `keywords`; ValueError naming the keywords `command` does not declare
/// and those it knows, with `otherKeywords` (the call's own).
std::string commandLineWord(const std::string& function, const focus::Command& command, const py::dict& keywords,
                            const std::vector<std::string>& otherKeywords = {})
{
    std::string word = command.name;
    std::vector<std::string> unknown;
    for (auto [key, value] : keywords) {
        const std::string name = py::str(key).cast<std::string>();
        const bool declared = std::any_of(command.modifiers.begin(), command.modifiers.end(),
                                          [&](const auto& modifier) { return modifier.first == name; });
        if (declared)
            word += ":" + name + "=" + modifierText(name, value);
        else
            unknown.push_back(name);
    }
    if (unknown.empty())
        return word;
    std::vector<std::string> known;
    for (const auto& modifier : command.modifiers)
        known.push_back(modifier.first);
    known.insert(known.end(), otherKeywords.begin(), otherKeywords.end());
    throw py::value_error(function + ": unknown keyword" + (unknown.size() > 1 ? "s " : " ")
                          + OIIO::Strutil::join(unknown, ", ") + " (known: " + OIIO::Strutil::join(known, ", ") + ")");
}

/// The session keywords taken out of `keywords`, which keeps the command's modifiers.
SessionKeywords takeSessionKeywords(py::dict& keywords)
{
    SessionKeywords session;
    if (keywords.contains("threads"))
        session.threads = keywords.attr("pop")("threads").cast<int>();
    if (keywords.contains("colorconfig"))
        session.colorConfig = keywords.attr("pop")("colorconfig").cast<std::string>();
    if (keywords.contains("maxmem"))
        session.maxMemory_bytes = keywords.attr("pop")("maxmem").cast<uint64_t>();
    return session;
}

/// One command run on a private Session: its output text kept, its warnings raised as Python warnings.
class CommandCall {
public:
    explicit CommandCall(const SessionKeywords& keywords)
    {
        session_.nthreads = keywords.threads;
        session_.colorConfigPath = keywords.colorConfig;
        session_.maxMemory_bytes = keywords.maxMemory_bytes;
    }

    focus::Session& session() { return session_; }
    std::string output() const { return out_.str(); }

    /// Runs `word` ("--cmd:key=value…") with `args`, the GIL released; RuntimeError (ValueError when
    /// `badValue`) with the session's one-line error when it fails.
    void run(const focus::Command& command, const std::string& word, const std::vector<std::string>& args,
             bool badValue = false)
    {
        const focus::Modifiers modifiers = focus::Modifiers::parse(word, nullptr);
        bool ok = false;
        {
            py::gil_scoped_release release;
            ok = command.run(session_, modifiers, args);
        }
        raiseWarnings();
        if (ok)
            return;
        if (badValue)
            throw py::value_error(session_.error());
        throw std::runtime_error(session_.error());
    }

private:
    void raiseWarnings()
    {
        const std::string prefix = "focustool: warning: ";
        std::istringstream lines(err_.str());
        for (std::string line; std::getline(lines, line);)
            if (OIIO::Strutil::starts_with(line, prefix)
                && PyErr_WarnEx(PyExc_RuntimeWarning, line.substr(prefix.size()).c_str(), 1) < 0)
                throw py::error_already_set();
        err_.str("");
    }

    std::ostringstream out_, err_;
    focus::Session session_{out_, err_};
};

/// The image a call works on, as the stack holds it: an ImageBuf as it is (not owned), or a NumPy array
/// H×W×C (or H×W) wrapped without a copy when it is float32 with each pixel's channels adjacent, else
/// converted to that first; `channels` names an array's channels.
struct StackInput {
    focus::StackImage image;
    py::object array;  ///< the array the ImageBuf wraps, kept alive for the call
};

StackInput arrayInput(py::handle value, const py::object& channels)
{
    if (channels.is_none())
        throw py::value_error("a NumPy image needs channels=[...], one name per channel (R, G, B, A, Z, …)");
    // float32 in any layout: no copy when it is one already.
    py::array array = py::array_t<float, py::array::forcecast>::ensure(value);
    if (!array)
        throw py::type_error("a NumPy image must hold numbers");
    if (array.ndim() != 2 && array.ndim() != 3)
        throw py::value_error("a NumPy image is H×W×C (or H×W), not " + std::to_string(array.ndim())
                              + "-dimensional");
    const bool adjacentChannels = array.ndim() == 2 || array.strides(2) == sizeof(float);
    if (!adjacentChannels || array.strides(0) <= 0 || array.strides(1) <= 0)
        array = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(array);
    const int height = int(array.shape(0)), width = int(array.shape(1));
    const int nchannels = array.ndim() == 3 ? int(array.shape(2)) : 1;
    const auto names = channels.cast<std::vector<std::string>>();
    if (int(names.size()) != nchannels)
        throw py::value_error("channels= names " + std::to_string(names.size()) + " channels, the array has "
                              + std::to_string(nchannels));
    OIIO::ImageSpec spec(width, height, nchannels, OIIO::TypeFloat);
    spec.channelnames = names;
    const auto indexOf = [&](const char* name) {
        const auto it = std::find(names.begin(), names.end(), name);
        return it == names.end() ? -1 : int(it - names.begin());
    };
    spec.alpha_channel = indexOf("A");
    spec.z_channel = indexOf("Z");
    auto buf = std::make_shared<OIIO::ImageBuf>(spec, const_cast<void*>(array.data()), array.strides(1),
                                                array.strides(0));
    return {{buf, "array", {}}, array};
}

StackInput stackInput(py::handle value, const py::object& channels)
{
    if (py::isinstance<OIIO::ImageBuf>(value)) {
        if (!channels.is_none())
            throw py::value_error("channels= names a NumPy array's channels; an ImageBuf has its own");
        OIIO::ImageBuf* buf = value.cast<OIIO::ImageBuf*>();
        const std::string name = buf->name().empty() ? std::string("image") : std::string(buf->name());
        return {{std::shared_ptr<OIIO::ImageBuf>(buf, [](OIIO::ImageBuf*) {}), name, {}}, py::none()};
    }
    if (py::isinstance<py::array>(value))
        return arrayInput(value, channels);
    throw py::type_error("the image must be an OpenImageIO.ImageBuf or a NumPy array H×W×C, not "
                         + py::str(py::type::handle_of(value).attr("__name__")).cast<std::string>());
}

/// The image a command left on top of the stack, as a Python ImageBuf; a copy if it is the caller's own.
py::object stackResult(focus::Session& session, const StackInput& input)
{
    OIIO::ImageBuf* result = session.stack.back().buf.get();
    if (result == input.image.buf.get())
        return py::cast(OIIO::ImageBuf(*result));
    return py::cast(std::move(*result));
}

/// The session's lens ← a focus.Lens: every value of it given, as a --lens naming them all would.
void giveLens(focus::Session& session, const focus::Lens& lens)
{
    session.lens = lens;
    session.lensGiven = true;
    session.lensValuesGiven = {focus::LensValue::FocalLength, focus::LensValue::FilmBack, focus::LensValue::FNumber,
                               focus::LensValue::FocusDistance};
}

/// Runs command `name` on `image` (on the stack) with `args`, the modifiers `kwargs`, and `lens` unless it is None
/// (the image's header then, as the command line without --lens); the image the command leaves, when
/// `returnsImage`, else None.
py::object runOnImage(const std::string& function, const std::string& name, py::handle image, const py::object& lens,
                      const py::kwargs& kwargs, const std::vector<std::string>& args, bool returnsImage)
{
    py::dict keywords(kwargs);
    const py::object channels = keywords.contains("channels") ? keywords.attr("pop")("channels") : py::none();
    const SessionKeywords session = takeSessionKeywords(keywords);
    const focus::Command& command = builtIn(name);
    const std::string word = commandLineWord(function, command, keywords, kImageKeywords);
    StackInput input = stackInput(image, channels);
    CommandCall call(session);
    if (!lens.is_none())
        giveLens(call.session(), lens.cast<focus::Lens>());
    call.session().stack.push_back(input.image);
    call.run(command, word, args);
    return returnsImage ? stackResult(call.session(), input) : py::none();
}

/// `base` with --lens's modifiers `kwargs` applied (units= first, so focus= is read in them).
focus::Lens lensWith(const focus::Lens& base, const py::kwargs& kwargs)
{
    py::dict keywords(kwargs);
    const focus::Command& command = builtIn("--lens");
    const std::string word = commandLineWord("Lens", command, keywords);
    CommandCall call(SessionKeywords{});
    call.session().lens = base;
    call.run(command, word, {}, /*badValue=*/true);
    return call.session().lens;
}

const char* cocModelName(focus::CocModel model) { return model == focus::CocModel::Potmesil ? "potmesil" : "fov"; }

std::string lensRepr(const focus::Lens& lens)
{
    const double focusInUnits = lens.focusDistance_mm / focus::millimetresPer(lens.sceneUnits);
    const auto number = [](double x) { return py::str(py::float_(x)).cast<std::string>(); };
    std::string repr = "focus.Lens(focal=" + number(lens.focalLength_mm) + ", fstop=" + number(lens.fNumber)
                       + ", focus=" + number(focusInUnits) + ", units='" + focus::lengthUnitName(lens.sceneUnits)
                       + "', sensor=" + number(lens.sensorWidth_mm) + ", model='" + cocModelName(lens.cocModel) + "'";
    if (lens.acceptableCoc_mm > 0)
        repr += ", coc=" + number(lens.acceptableCoc_mm);
    return repr + ")";
}

py::dict lensInfo(const focus::Lens& lens)
{
    CommandCall call(SessionKeywords{});
    giveLens(call.session(), lens);
    call.run(builtIn("--lensinfo"), "--lensinfo", {}, /*badValue=*/true);
    return py::module_::import("json").attr("loads")(call.output());
}

py::object readImage(const std::string& path, py::kwargs kwargs)
{
    py::dict keywords(kwargs);
    const SessionKeywords session = takeSessionKeywords(keywords);
    const focus::Command& command = builtIn("-i");
    const std::string word = commandLineWord("read", command, keywords, kSessionKeywords);
    CommandCall call(session);
    call.run(command, word, {path});
    return py::cast(std::move(*call.session().stack.back().buf));
}

void writeImage(py::handle image, const std::string& path, const py::kwargs& kwargs)
{
    runOnImage("write", "-o", image, py::none(), kwargs, {path}, /*returnsImage=*/false);
}

/// focus.run(args, out=None, err=None): the focustool command line `args` (without the program's name) in this
/// process, the GIL released; what it prints written to `out` and `err` (default sys.stdout, sys.stderr) once it
/// returns. focustool's exit status: 0 done, 1 a command failed, 2 the command line does not parse.
int runCommandLine(const std::vector<std::string>& args, py::object out, py::object err)
{
    std::ostringstream outText, errText;
    int status = 0;
    {
        py::gil_scoped_release release;
        status = focus::runCommandLine(args, outText, errText);
    }
    const py::module_ sys = py::module_::import("sys");
    (out.is_none() ? sys.attr("stdout") : out).attr("write")(outText.str());
    (err.is_none() ? sys.attr("stderr") : err).attr("write")(errText.str());
    return status;
}

}  // namespace

PYBIND11_MODULE(_focus, m)
{
    m.doc() = "focustool's commands as functions: images are OpenImageIO ImageBufs (or NumPy arrays with "
              "channels=[...]), options are the commands' modifiers as keywords (docs/python.md)";
    // Registers ImageBuf, which the functions take and return.
    const py::module_ oiio = py::module_::import("OpenImageIO");
    if (!py::isinstance<OIIO::ImageBuf>(oiio.attr("ImageBuf")()))
        throw py::import_error("focus: OpenImageIO's Python module was built with another pybind11 ABI, so its "
                               "ImageBuf is not this module's OIIO::ImageBuf");
    m.attr("__version__") = FOCUS_VERSION;

    py::class_<focus::Lens>(m, "Lens", "A thin lens: focustool's --lens, its modifiers as keywords")
        .def(py::init([](py::kwargs kwargs) { return lensWith(focus::Lens{}, kwargs); }),
             "Lens(focal=55, fstop=2.8, focus=0.55, units='m', sensor=36, model='fov', coc=...): --lens's "
             "modifiers; the rest keep focustool's defaults")
        .def("replace", &lensWith, "A copy with these --lens modifiers changed (a focus pull: replace(focus=1.2))")
        .def_property_readonly("focal", [](const focus::Lens& l) { return l.focalLength_mm; }, "focal length, mm")
        .def_property_readonly("fstop", [](const focus::Lens& l) { return l.fNumber; }, "aperture number")
        .def_property_readonly(
            "focus", [](const focus::Lens& l) { return l.focusDistance_mm / focus::millimetresPer(l.sceneUnits); },
            "focus distance, in the scene units")
        .def_property_readonly("units", [](const focus::Lens& l) { return focus::lengthUnitName(l.sceneUnits); },
                               "scene units of depth and focus")
        .def_property_readonly("sensor", [](const focus::Lens& l) { return l.sensorWidth_mm; },
                               "film-back width, mm")
        .def_property_readonly("model", [](const focus::Lens& l) { return cocModelName(l.cocModel); },
                               "circle of confusion model: fov or potmesil")
        .def_property_readonly("coc", [](const focus::Lens& l) { return l.acceptableCoc_mm; },
                               "film-plane circle for the depth-of-field limits, mm (0: D/1000)")
        .def("__repr__", &lensRepr);

    m.def("lensinfo", &lensInfo, py::arg("lens"),
          "The lens's figures as focustool --lensinfo prints them: hyperfocal distance, depth-of-field limits, …");
    m.def("read", &readImage, py::arg("path"),
          "Reads an image (flat or deep) converted to scene-linear, as focustool -i; keywords: -i's modifiers "
          "(subimage, colorspace), threads, colorconfig, maxmem");
    m.def("write", &writeImage, py::arg("image"), py::arg("path"),
          "Writes an image atomically, encoded for its file type, as focustool -o; keywords: -o's modifiers "
          "(type, colorspace), threads, colorconfig, channels (NumPy)");
    m.def("run", &runCommandLine, py::arg("args"), py::arg("out") = py::none(), py::arg("err") = py::none(),
          "Runs a focustool command line (the arguments after the program's name) in this process; returns its "
          "exit status, writing what it prints to out and err (default sys.stdout, sys.stderr)");
    m.def(
        "frames_of",
        [](const std::vector<std::string>& args) {
            std::string error;
            std::vector<int> frames = focus::framesOf(args, &error);
            if (!error.empty())
                throw py::value_error(error);
            return frames;
        },
        py::arg("args"), "The frame numbers a focustool command line runs (empty without a frame pattern)");
    for (const char* name : {"defocus", "refocus", "freqmap"})
        m.def(
            name,
            [name = std::string(name)](py::handle image, const py::object& lens, const py::kwargs& kwargs) {
                return runOnImage(name, "--" + name, image, lens, kwargs, {}, /*returnsImage=*/true);
            },
            py::arg("image"), py::arg("lens") = py::none(),
            (std::string("focustool --") + name
             + " on the image through the lens (None: the lens in the image's header); keywords: its modifiers "
               "(docs/commands.md), threads, colorconfig, channels (NumPy)")
                .c_str());
}
