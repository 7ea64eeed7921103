// MUST NOT LINK: proves the no-heap guard of firmware/mcu (test mcu.no_heap.new).
int main() {
  int* volatile p = new int(42);
  const int v = *p;
  delete p;
  return v == 42 ? 0 : 1;
}
