// The PSF kinds' registration. Each kind is one file in this folder holding its doc, its validation and its
// construction, and exports one PsfKindEntry; psf.cpp lists the entries. A new kind is that file, its PsfKind
// value (and any parameter of its own in PsfParams), and one line in the list.
#pragma once
#include <memory>
#include <string>

#include "focus/psf.h"

namespace focus::detail {

struct PsfKindEntry {
    PsfKind kind;
    const char* name;  ///< the psf= value
    /// Empty when `params` and the lens suit the kind (params.aspect already checked); otherwise one line naming
    /// the value that is wrong.
    std::string (*whyUnusable)(const PsfParams& params, const Lens& lens, int imageWidth_px);
    /// The kind's PSF for validated `params`; nullptr with a one-line *error for what validation cannot see (an
    /// unreadable kernel file).
    std::unique_ptr<Psf> (*make)(const PsfParams& params, const Lens& lens, int imageWidth_px, std::string* error);
};

extern const PsfKindEntry kLommelPsfKind;
extern const PsfKindEntry kAiryPsfKind;
extern const PsfKindEntry kDiscPsfKind;
extern const PsfKindEntry kGaussianPsfKind;
extern const PsfKindEntry kBladesPsfKind;
extern const PsfKindEntry kImagePsfKind;

/// What every kind accepts: no parameter of its own.
inline std::string nothingToCheck(const PsfParams&, const Lens&, int) { return ""; }

/// "psf NAME=VALUE" and `why`, for a kind's one-line refusal.
std::string psfParamProblem(const char* name, double value, const char* why);

}  // namespace focus::detail
