#include "model/mjcf_edit.hpp"

#include <tinyxml2.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace frugal::model::mjcf {
namespace {

using tinyxml2::XMLDocument;
using tinyxml2::XMLElement;
using tinyxml2::XMLNode;

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read the included file " + p.string());
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

XMLElement* find_in(XMLElement* e, const char* element, const std::string& name) {
  for (XMLElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
    const char* n = c->Attribute("name");
    if (std::string(c->Name()) == element && n && name == n) return c;
    if (XMLElement* f = find_in(c, element, name)) return f;
  }
  return nullptr;
}

// Replaces every <include file> under e by the included root's children; returns how many it replaced.
int expand_includes(XMLDocument& doc, XMLElement* e, const std::filesystem::path& dir) {
  int n = 0;
  for (XMLElement* c = e->FirstChildElement(); c;) {
    XMLElement* next = c->NextSiblingElement();
    if (std::string(c->Name()) == "include") {
      const char* file = c->Attribute("file");
      if (!file) throw std::runtime_error("<include> without a file attribute");
      XMLDocument inc;
      const std::string text = read_text(dir / file);
      if (inc.Parse(text.c_str(), text.size()) != tinyxml2::XML_SUCCESS || !inc.RootElement())
        throw std::runtime_error(std::string("included file ") + file + " is not valid XML: " + (inc.ErrorStr() ? inc.ErrorStr() : ""));
      XMLNode* at = c;
      for (const XMLNode* k = inc.RootElement()->FirstChild(); k; k = k->NextSibling()) at = e->InsertAfterChild(at, k->DeepClone(&doc));
      e->DeleteChild(c);
      ++n;
    } else {
      n += expand_includes(doc, c, dir);
    }
    c = next;
  }
  return n;
}

std::string vector_text(const double* x, int n) {
  std::string s;
  for (int i = 0; i < n; ++i) s += (i ? " " : "") + number_text(x[i]);
  return s;
}

}  // namespace

std::string number_text(double x) {
  char buf[32];
  for (int precision = 15; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, x);
    if (std::strtod(buf, nullptr) == x) break;
  }
  return buf;
}

Document::Document(const std::string& text, const std::string& include_dir) : doc_(std::make_unique<XMLDocument>()) {
  if (doc_->Parse(text.c_str(), text.size()) != tinyxml2::XML_SUCCESS)
    throw std::runtime_error(std::string("not valid XML: ") + (doc_->ErrorStr() ? doc_->ErrorStr() : ""));
  XMLElement* root = doc_->RootElement();
  if (!root || std::string(root->Name()) != "mujoco") throw std::runtime_error("the root element is not <mujoco>");
  for (int depth = 0; expand_includes(*doc_, root, include_dir) > 0; ++depth)
    if (depth > 20) throw std::runtime_error("<include> nested more than 20 deep (a file including itself?)");
}

Document::~Document() = default;
Document::Document(Document&&) noexcept = default;

XMLElement* Document::find(const char* element, const std::string& name) const {
  return find_in(doc_->RootElement(), element, name);
}

XMLElement* Document::child(XMLElement* parent, const char* name, bool first) {
  if (XMLElement* c = parent->FirstChildElement(name)) return c;
  XMLElement* c = doc_->NewElement(name);
  if (first) parent->InsertFirstChild(c);
  else parent->InsertEndChild(c);
  return c;
}

bool Document::has_body(const std::string& body) const { return find("body", body) != nullptr; }

bool Document::add_free_joint(const std::string& body, const std::string& name) {
  XMLElement* b = find("body", body);
  if (!b) return false;
  XMLElement* j = doc_->NewElement("freejoint");
  j->SetAttribute("name", name.c_str());
  b->InsertFirstChild(j);
  return true;
}

void Document::add_floor(const std::string& name) {
  XMLElement* root = doc_->RootElement();
  XMLElement* asset = child(root, "asset");
  XMLElement* tex = doc_->NewElement("texture");
  tex->SetAttribute("name", name.c_str());
  tex->SetAttribute("type", "2d");
  tex->SetAttribute("builtin", "checker");
  tex->SetAttribute("rgb1", "0.84 0.84 0.82");
  tex->SetAttribute("rgb2", "0.70 0.72 0.74");
  tex->SetAttribute("width", 512);
  tex->SetAttribute("height", 512);
  asset->InsertEndChild(tex);
  XMLElement* mat = doc_->NewElement("material");
  mat->SetAttribute("name", name.c_str());
  mat->SetAttribute("texture", name.c_str());
  mat->SetAttribute("texrepeat", "2 2");
  mat->SetAttribute("texuniform", "true");
  asset->InsertEndChild(mat);
  XMLElement* g = doc_->NewElement("geom");
  g->SetAttribute("name", name.c_str());
  g->SetAttribute("type", "plane");
  g->SetAttribute("size", "0 0 0.05");
  g->SetAttribute("pos", "0 0 0");
  g->SetAttribute("material", name.c_str());
  g->SetAttribute("condim", 3);
  g->SetAttribute("contype", 1);
  g->SetAttribute("conaffinity", 1);
  child(root, "worldbody")->InsertFirstChild(g);
}

bool Document::add_site(const std::string& body, const std::string& name, const std::array<double, 3>& pos,
                        const std::array<double, 4>& quat) {
  XMLElement* b = find("body", body);
  if (!b) return false;
  XMLElement* s = doc_->NewElement("site");
  s->SetAttribute("name", name.c_str());
  s->SetAttribute("pos", vector_text(pos.data(), 3).c_str());
  s->SetAttribute("quat", vector_text(quat.data(), 4).c_str());
  s->SetAttribute("size", "0.008");
  s->SetAttribute("group", 5);
  b->InsertEndChild(s);
  return true;
}

void Document::add_joint_equality(const std::string& name, const std::string& follower, const std::string& driver, double c0,
                                  double c1, const std::array<double, 2>& solref) {
  XMLElement* eq = child(doc_->RootElement(), "equality");
  XMLElement* j = doc_->NewElement("joint");
  j->SetAttribute("name", name.c_str());
  j->SetAttribute("joint1", follower.c_str());
  j->SetAttribute("joint2", driver.c_str());
  const double poly[5] = {c0, c1, 0, 0, 0};
  j->SetAttribute("polycoef", vector_text(poly, 5).c_str());
  j->SetAttribute("solref", vector_text(solref.data(), 2).c_str());
  eq->InsertEndChild(j);
}

bool Document::set_joint_equality_solref(const std::string& follower, const std::array<double, 2>& solref) {
  bool found = false;
  for (XMLElement* eq = doc_->RootElement()->FirstChildElement("equality"); eq; eq = eq->NextSiblingElement("equality"))
    for (XMLElement* j = eq->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint"))
      if (const char* j1 = j->Attribute("joint1"); j1 && follower == j1) {
        j->SetAttribute("solref", vector_text(solref.data(), 2).c_str());
        found = true;
      }
  return found;
}

bool Document::set_joint_attribute(const std::string& joint, const std::string& attribute, const std::string& value) {
  XMLElement* j = find("joint", joint);
  if (!j) return false;
  j->SetAttribute(attribute.c_str(), value.c_str());
  return true;
}

void Document::set_option(const std::string& attribute, const std::string& value) {
  child(doc_->RootElement(), "option", true)->SetAttribute(attribute.c_str(), value.c_str());
}

void Document::set_compiler(const std::string& attribute, const std::string& value) {
  child(doc_->RootElement(), "compiler", true)->SetAttribute(attribute.c_str(), value.c_str());
}

void Document::prepend_base_to_keys(const std::string& base_qpos) {
  for (XMLElement* kf = doc_->RootElement()->FirstChildElement("keyframe"); kf; kf = kf->NextSiblingElement("keyframe"))
    for (XMLElement* k = kf->FirstChildElement("key"); k; k = k->NextSiblingElement("key")) {
      if (const char* q = k->Attribute("qpos")) k->SetAttribute("qpos", (base_qpos + " " + q).c_str());
      if (const char* v = k->Attribute("qvel")) k->SetAttribute("qvel", (std::string("0 0 0 0 0 0 ") + v).c_str());
    }
}

std::string Document::text() const {
  tinyxml2::XMLPrinter printer;
  doc_->Print(&printer);
  return printer.CStr();
}

}  // namespace frugal::model::mjcf
