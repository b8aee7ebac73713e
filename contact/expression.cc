#include "contact/expression.hh"

#include <muParser.h>

#include <stdexcept>

namespace cmg::contact {

// The parser binds its variables by address, so they live next to it and a
// copy of an Expression builds a fresh parser instead of copying this one.
struct Expression::Parser {
  mu::Parser parser;
  double x = 0, y = 0, z = 0, t = 0;
};

Expression::Expression() = default;
Expression::Expression(double value) : value_(value) {}
Expression::Expression(const std::string& text) : text_(text) { parse(); }

Expression::Expression(const Expression& other)
    : text_(other.text_), value_(other.value_), uses_time_(other.uses_time_) {
  if (other.parser_) parse();
}

Expression& Expression::operator=(const Expression& other) {
  if (this != &other) {
    Expression copy(other);
    *this = std::move(copy);
  }
  return *this;
}

Expression::Expression(Expression&&) noexcept = default;
Expression& Expression::operator=(Expression&&) noexcept = default;
Expression::~Expression() = default;

void Expression::parse() {
  auto p = std::make_unique<Parser>();
  try {
    p->parser.DefineVar("x", &p->x);
    p->parser.DefineVar("y", &p->y);
    p->parser.DefineVar("z", &p->z);
    p->parser.DefineVar("t", &p->t);
    p->parser.DefineConst("pi", 3.14159265358979323846);
    p->parser.SetExpr(text_);
    // muParser parses lazily; asking for the used variables forces the parse
    // here so that errors surface at construction, not in the middle of assembly.
    const auto& used = p->parser.GetUsedVar();
    uses_time_ = used.count("t") > 0;
    if (used.empty()) {
      value_ = p->parser.Eval();
      return;  // folded to a constant, no parser kept
    }
    p->parser.Eval();  // first evaluation builds the bytecode
  } catch (const mu::Parser::exception_type& e) {
    throw std::runtime_error("cannot parse expression \"" + text_ + "\": " + e.GetMsg());
  }
  parser_ = std::move(p);
}

double Expression::evaluate(double x, double y, double z, double t) const {
  parser_->x = x, parser_->y = y, parser_->z = z, parser_->t = t;
  try {
    return parser_->parser.Eval();
  } catch (const mu::Parser::exception_type& e) {
    throw std::runtime_error("cannot evaluate expression \"" + text_ + "\": " + e.GetMsg());
  }
}

VectorExpression::VectorExpression(std::initializer_list<Expression> components) {
  if (components.size() > 3)
    throw std::runtime_error("a vector expression has at most 3 components, got " + std::to_string(components.size()));
  int k = 0;
  for (const auto& c : components) c_[k++] = c;
}

VectorExpression::VectorExpression(const std::vector<std::string>& components) {
  if (components.size() > 3)
    throw std::runtime_error("a vector expression has at most 3 components, got " + std::to_string(components.size()));
  int k = 0;
  for (const auto& c : components) c_[k++] = Expression(c);
}

bool VectorExpression::is_constant() const { return c_[0].is_constant() && c_[1].is_constant() && c_[2].is_constant(); }

bool VectorExpression::is_zero() const {
  for (const auto& c : c_)
    if (!c.is_constant() || c.constant_value() != 0.0) return false;
  return true;
}

}  // namespace cmg::contact
