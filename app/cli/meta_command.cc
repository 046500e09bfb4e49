// `limbus meta`: the metadata limbus derives from an image file, in the
// sidecar format of docs/metadata.md, so that a user can see and edit it.
#include <iostream>
#include <memory>

#include "cli/commands.h"
#include "limbus/io/metadata.h"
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

int RunMeta(const std::vector<std::string>& images, const std::string& out, const GridOutPaths& grid,
            const ReadOptions& read_options) {
  std::vector<NamedPath> inputs;
  for (const std::string& image : images) inputs.push_back({"image", image});
  std::vector<NamedPath> declared = grid.Declared();
  declared.push_back({"--out", out});
  OutputFiles outputs(declared, inputs);
  GridOutContent content;
  content.what = "the navigation";
  content.area_id = "limbus";
  // A sidecar alone (limbus disk --corrected-meta's, say): its navigation as an area.
  if (images.size() == 1 && std::filesystem::path(images.front()).extension() == ".json") {
    const ImageMetadata meta = LoadImageMetadata(images.front());
    if (grid.area.empty()) throw UsageError(images.front() + ": a sidecar is read for --area; give --area OUT.yaml");
    if (grid.NeedsImage())
      throw UsageError(std::string(grid.geotiff.empty() ? "--netcdf" : "--geotiff") + ": " + images.front() +
                       " is a sidecar: the file needs the image");
    WriteGridOutputs(grid, meta, content, std::cerr, &outputs);
    outputs.Commit();
    return 0;
  }
  ImageInput input = ReadImageInput({images.begin(), images.end()}, read_options);
  std::vector<NamedPath> read;  // with a SEVIRI prologue found beside the segments
  for (const std::string& f : input.files) read.push_back({"file read", f});
  outputs.CheckAgainst(read);
  const ImageMetadata meta = MetadataFor("", &input);
  const std::string json = ImageMetadataToJson(meta, Comment(input));
  for (const NavigationSource& n : input.navigation)
    std::cerr << n.field << " = " << n.value << "  (" << n.from << ")\n";
  for (const std::string& note : input.notes) std::cerr << "note: " << note << "\n";
  content.image = &input.image;
  content.notes = {Comment(input)};
  content.notes.insert(content.notes.end(), input.notes.begin(), input.notes.end());
  content.title = input.platform + " " + input.channel + " (" + input.format + "), its own navigation";
  WriteGridOutputs(grid, meta, content, std::cerr, &outputs);
  if (out.empty()) {
    std::cout << json;
  } else {
    outputs.WriteText(out, json, "metadata file");
  }
  outputs.Commit();
  return 0;
}

}  // namespace

Command RegisterMeta(CLI::App& app) {
  struct Options {
    std::vector<std::string> images;
    std::string out;
    GridOutPaths grid;
    ReadOptions read;
  };
  auto o = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("meta",
                                     "Print the metadata limbus derives from an image file (HRIT segments, GOES-R "
                                     "netCDF, SEVIRI native) as a sidecar JSON");
  sub->add_option("images", o->images, "The image's files, as limbus disk takes them")->required();
  sub->add_option("--out", o->out, "Write the sidecar JSON here instead of printing it");
  AddGridOutOptions(sub, &o->grid, "its navigation (for --area the image may be a sidecar JSON)");
  AddChannelOption(sub, &o->read);
  return {sub, [o] { return RunMeta(o->images, o->out, o->grid, o->read); }};
}

}  // namespace limbus::app
