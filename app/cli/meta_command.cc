// `limbus meta`: the metadata limbus derives from an image file, in the
// sidecar format of docs/metadata.md, so that a user can see and edit it.
#include <iostream>
#include <memory>

#include "cli/commands.h"
#include "limbus/io/output_files.h"
#include "limbus/jobs/disk_job.h"

namespace limbus::app {

void AddChannelOption(CLI::App* sub, ReadOptions* options) {
  sub->add_option("--channel", options->channel,
                  "SEVIRI native files: the VIS/IR channel to read (VIS006 ... IR_134; default IR_108); HRIT "
                  "files of several channels: the one whose segments to read (IR_108, HRV, B11, ...)");
}

namespace {

std::string Comment(const ImageInput& input) {
  std::string c = "derived by limbus meta from " + input.format + ":";
  for (const std::string& f : input.files) c += " " + f;
  for (const NavigationSource& n : input.navigation) c += "; " + n.field + " from " + n.from;
  return c;
}

}  // namespace

Command RegisterMeta(CLI::App& app) {
  struct Options {
    std::vector<std::string> images;
    std::string out;
    ReadOptions read;
  };
  auto o = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("meta",
                                     "Print the metadata limbus derives from an image file (HRIT segments, GOES-R "
                                     "netCDF, SEVIRI native) as a sidecar JSON");
  sub->add_option("images", o->images, "The image's files, as limbus disk takes them")->required();
  sub->add_option("--out", o->out, "Write the sidecar JSON here instead of printing it");
  AddChannelOption(sub, &o->read);
  return {sub, [o] {
            std::vector<NamedPath> inputs;
            for (const std::string& image : o->images) inputs.push_back({"image", image});
            OutputFiles outputs({{"--out", o->out}}, inputs);
            ImageInput input = ReadImageInput({o->images.begin(), o->images.end()}, o->read);
            std::vector<NamedPath> read;  // with a SEVIRI prologue found beside the segments
            for (const std::string& f : input.files) read.push_back({"file read", f});
            outputs.CheckAgainst(read);
            const ImageMetadata meta = MetadataFor("", &input);
            const std::string json = ImageMetadataToJson(meta, Comment(input));
            for (const NavigationSource& n : input.navigation)
              std::cerr << n.field << " = " << n.value << "  (" << n.from << ")\n";
            for (const std::string& note : input.notes) std::cerr << "note: " << note << "\n";
            if (o->out.empty()) {
              std::cout << json;
              return 0;
            }
            outputs.WriteText(o->out, json, "metadata file");
            outputs.Commit();
            return 0;
          }};
}

}  // namespace limbus::app
