#include "model/urdf.hpp"

#include <tinyxml2.h>

#include <cstdlib>
#include <filesystem>
#include <set>

namespace frugal::model::urdf {
namespace {

namespace fs = std::filesystem;
using tinyxml2::XMLDocument;
using tinyxml2::XMLElement;

std::optional<double> number_attribute(const XMLElement* e, const char* name) {
  if (!e) return std::nullopt;
  double x = 0;
  if (e->QueryDoubleAttribute(name, &x) != tinyxml2::XML_SUCCESS) return std::nullopt;
  return x;
}

std::string text_attribute(const XMLElement* e, const char* name) {
  const char* s = e ? e->Attribute(name) : nullptr;
  return s ? s : "";
}

}  // namespace

const Joint* Robot::joint(const std::string& name) const {
  for (const Joint& j : joints)
    if (j.name == name) return &j;
  return nullptr;
}

Robot parse(const std::string& text, std::string* error) {
  Robot r;
  XMLDocument doc;
  if (doc.Parse(text.c_str(), text.size()) != tinyxml2::XML_SUCCESS) {
    *error = std::string("not valid XML: ") + (doc.ErrorStr() ? doc.ErrorStr() : "");
    return r;
  }
  const XMLElement* robot = doc.RootElement();
  if (!robot || std::string(robot->Name()) != "robot") {
    *error = "the root element is not <robot>";
    return r;
  }
  r.name = text_attribute(robot, "name");
  for (const XMLElement* link = robot->FirstChildElement("link"); link; link = link->NextSiblingElement("link")) {
    r.links.push_back(text_attribute(link, "name"));
    for (const char* kind : {"visual", "collision"})
      for (const XMLElement* g = link->FirstChildElement(kind); g; g = g->NextSiblingElement(kind)) {
        const XMLElement* geometry = g->FirstChildElement("geometry");
        const XMLElement* mesh = geometry ? geometry->FirstChildElement("mesh") : nullptr;
        if (mesh) r.meshes.push_back({text_attribute(mesh, "filename"), r.links.back(), std::string(kind) == "collision"});
      }
  }
  std::set<std::string> children;
  for (const XMLElement* e = robot->FirstChildElement("joint"); e; e = e->NextSiblingElement("joint")) {
    Joint j;
    j.name = text_attribute(e, "name");
    j.type = text_attribute(e, "type");
    j.parent = text_attribute(e->FirstChildElement("parent"), "link");
    j.child = text_attribute(e->FirstChildElement("child"), "link");
    children.insert(j.child);
    const XMLElement* limit = e->FirstChildElement("limit");
    j.effort = number_attribute(limit, "effort");
    j.velocity = number_attribute(limit, "velocity");
    j.friction = number_attribute(e->FirstChildElement("dynamics"), "friction");
    if (const XMLElement* mimic = e->FirstChildElement("mimic")) {
      j.has_mimic = true;
      j.mimic_joint = text_attribute(mimic, "joint");
      j.mimic_multiplier = number_attribute(mimic, "multiplier").value_or(1.0);  // URDF's defaults
      j.mimic_offset = number_attribute(mimic, "offset").value_or(0.0);
    }
    r.joints.push_back(j);
  }
  for (const XMLElement* t = robot->FirstChildElement("transmission"); t; t = t->NextSiblingElement("transmission"))
    for (const XMLElement* tj = t->FirstChildElement("joint"); tj; tj = tj->NextSiblingElement("joint"))
      for (Joint& j : r.joints)
        if (j.name == text_attribute(tj, "name")) j.has_transmission = true;
  for (const std::string& l : r.links)
    if (!children.count(l)) {
      if (!r.root_link.empty()) {
        *error = "links '" + r.root_link + "' and '" + l + "' are both roots (no joint's child)";
        return r;
      }
      r.root_link = l;
    }
  return r;
}

std::string with_mujoco_compiler(const std::string& text, const std::vector<std::pair<std::string, std::string>>& attributes,
                                 std::string* error) {
  XMLDocument doc;
  if (doc.Parse(text.c_str(), text.size()) != tinyxml2::XML_SUCCESS || !doc.RootElement()) {
    *error = std::string("not valid XML: ") + (doc.ErrorStr() ? doc.ErrorStr() : "");
    return "";
  }
  XMLElement* robot = doc.RootElement();
  XMLElement* mujoco = robot->FirstChildElement("mujoco");
  if (!mujoco) mujoco = robot->InsertFirstChild(doc.NewElement("mujoco"))->ToElement();
  XMLElement* compiler = mujoco->FirstChildElement("compiler");
  if (!compiler) compiler = mujoco->InsertFirstChild(doc.NewElement("compiler"))->ToElement();
  for (const auto& [key, value] : attributes) compiler->SetAttribute(key.c_str(), value.c_str());
  tinyxml2::XMLPrinter printer;
  doc.Print(&printer);
  return printer.CStr();
}

std::string resolve_mesh(const std::string& filename, const std::string& urdf_dir, const std::string& mesh_dir,
                         std::vector<std::string>* tried) {
  std::vector<fs::path> candidates;
  std::string name = filename;
  const std::string package = "package://", file = "file://";
  if (name.rfind(file, 0) == 0) name = name.substr(file.size());
  if (name.rfind(package, 0) == 0) {
    const std::string rest = name.substr(package.size());
    const auto slash = rest.find('/');
    const std::string in_package = slash == std::string::npos ? rest : rest.substr(slash + 1);
    candidates = {fs::path(mesh_dir) / in_package, fs::path(mesh_dir) / fs::path(in_package).filename(),
                  fs::path(urdf_dir) / in_package, fs::path(urdf_dir).parent_path() / in_package};
  } else if (fs::path(name).is_absolute()) {
    candidates = {fs::path(name)};
  } else {
    candidates = {fs::path(mesh_dir) / name, fs::path(mesh_dir) / fs::path(name).filename(), fs::path(urdf_dir) / name};
  }
  std::error_code ec;
  for (const fs::path& c : candidates) {
    const std::string p = c.lexically_normal().string();
    if (tried) tried->push_back(p);
    if (fs::is_regular_file(c, ec)) return p;
  }
  return "";
}

}  // namespace frugal::model::urdf
